mmt_unit_test(master_unit_tests
  SOURCES model/haptic_loop_test.cpp model/haptic_proxy_test.cpp model/physics_world_test.cpp node/pose_gate_test.cpp
          node/face_observer_test.cpp node/model_error_test.cpp node/network_input_test.cpp node/transparency_test.cpp
          devices/falcon_test.cpp devices/sim_device_test.cpp devices/spacemouse_test.cpp
  LIBS mmt::master)
