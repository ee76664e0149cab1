# masa train-urban: the seeded urban-sound training set and libsvm training.
target_link_libraries(masa_cli PUBLIC masa::urban_training masa::classification)
