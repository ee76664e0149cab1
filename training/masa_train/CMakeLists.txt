# masa-train: libtorch training of the shipped models (built only with libtorch, see
# training/CMakeLists.txt). The data comes from the simulator on the fly.
add_library(masa_train_lib STATIC
  training_example.cpp example_pool.cpp stft_loss.cpp training_run.cpp enhancer_training.cpp
  enhancer_evaluation.cpp quality_dataset.cpp quality_training.cpp quality_evaluation.cpp)
target_include_directories(masa_train_lib PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_options(masa_train_lib PRIVATE ${MASA_WARNINGS})
target_link_libraries(masa_train_lib PUBLIC masa_demucs_torch masa::sim masa::scene_signals masa::beamforming
  masa::dsp masa::metrics masa::enhancement masa::nn masa::quality_estimation masa::audio_io masa::speech_corpus masa::scene_truth masa_qe_torch nlohmann_json::nlohmann_json ${TORCH_LIBRARIES})

add_executable(masa-train main.cpp)
target_compile_options(masa-train PRIVATE ${MASA_WARNINGS})
target_link_libraries(masa-train PRIVATE masa_train_lib masa::runtime CLI11::CLI11)

if(MASA_BUILD_TESTS)
  # Smoke trainings: a few seconds of libtorch each on 2 cores.
  masa_test(masa_train_tests SOURCES masa_train_test.cpp DEPS masa_train_lib masa::runtime LABELS libtorch TIMEOUT 300)
  masa_test(masa_train_quality_tests SOURCES quality_training_test.cpp DEPS masa_train_lib masa::runtime LABELS libtorch TIMEOUT 300)
endif()
