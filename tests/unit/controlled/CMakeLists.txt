mmt_unit_test(controlled_unit_tests
  SOURCES preprocess_test.cpp synthetic_scene_test.cpp tracker_test.cpp loss_monitor_test.cpp
  LIBS mmt::controlled)

mmt_unit_test(controlled_tracker_tests
  SOURCES particle_filter_test.cpp
  LIBS mmt::controlled)

# Sources, recording, object library, detection and preprocessing; the real-data tests skip without ../shared/data.
find_package(PCL 1.13 REQUIRED COMPONENTS common kdtree sample_consensus)
mmt_unit_test(controlled_sensing_tests
  SOURCES detection_test.cpp object_library_test.cpp sensing_test.cpp sources_test.cpp
  LIBS mmt::controlled pcl_kdtree pcl_sample_consensus ${PCL_IO_LIBRARY} ${PCL_SEGMENTATION_LIBRARY} ${CMAKE_DL_LIBS})

# The teleoperation side: the remote world (Bullet) and the slave (command gate, impedance controller).
mmt_unit_test(controlled_teleop_tests
  SOURCES sim/remote_world_test.cpp slave/contact_fusion_test.cpp slave/command_gate_test.cpp slave/impedance_test.cpp
  LIBS mmt::controlled)
