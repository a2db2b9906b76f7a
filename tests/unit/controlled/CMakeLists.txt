# The controlled domain's tests, one folder per room (the real-data tests skip without ../shared/data).
find_package(PCL 1.13 REQUIRED COMPONENTS common kdtree sample_consensus)
mmt_unit_test(controlled_sensing_tests
  SOURCES sensing/detection_test.cpp sensing/object_library_test.cpp sensing/preprocess_test.cpp
          sensing/sensing_test.cpp sensing/sources_test.cpp sensing/mesh_test.cpp sensing/mesh_file_test.cpp
          sensing/convex_parts_test.cpp
  LIBS mmt::sensing mmt::sim pcl_kdtree pcl_sample_consensus ${PCL_IO_LIBRARY} ${PCL_SEGMENTATION_LIBRARY}
       ${CMAKE_DL_LIBS})

mmt_unit_test(controlled_sim_tests
  SOURCES sim/synthetic_scene_test.cpp sim/remote_world_test.cpp sim/mesh_raycaster_test.cpp
  LIBS mmt::sim mmt::slave)

# The filters' accuracy tests run them through the evaluation runner (eval), as mmt-track-eval does.
mmt_unit_test(controlled_tracking_tests
  SOURCES tracking/particle_filter_test.cpp tracking/tracker_test.cpp tracking/loss_monitor_test.cpp
    tracking/imm_test.cpp tracking/distance_field_test.cpp tracking/mesh_tracking_test.cpp tracking/track_set_test.cpp
  LIBS mmt::tracking mmt::sim mmt::eval)

mmt_unit_test(controlled_eval_tests SOURCES eval/metrics_test.cpp LIBS mmt::eval)

mmt_unit_test(controlled_slave_tests
  SOURCES slave/command_gate_test.cpp slave/impedance_test.cpp slave/contact_fusion_test.cpp
          slave/slave_control_test.cpp slave/slave_test.cpp
  LIBS mmt::slave)

mmt_unit_test(controlled_node_tests SOURCES node/acquisition_test.cpp node/controlled_args_test.cpp node/tracking_step_test.cpp
  LIBS mmt::controlled)

mmt_unit_test(controlled_estimation_tests SOURCES estimation/estimation_test.cpp LIBS mmt::estimation)
