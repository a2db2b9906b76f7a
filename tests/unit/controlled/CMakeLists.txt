mmt_unit_test(controlled_unit_tests
  SOURCES preprocess_test.cpp synthetic_scene_test.cpp tracker_test.cpp
  LIBS mmt::controlled)
