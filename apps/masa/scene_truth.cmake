# Every command that reads a scene's truth.json goes through libs/scene_truth.
target_link_libraries(masa_cli PUBLIC masa::scene_truth)
