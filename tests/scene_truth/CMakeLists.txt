masa_test(test_scene_truth
  SOURCES test_scene_truth.cpp
  DEPS masa::scene_truth
  LABELS unit)
