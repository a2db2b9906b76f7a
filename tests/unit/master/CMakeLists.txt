mmt_unit_test(master_unit_tests
  SOURCES falcon_test.cpp haptic_loop_test.cpp haptic_proxy_test.cpp physics_world_test.cpp sim_device_test.cpp
          spacemouse_test.cpp pose_gate_test.cpp network_input_test.cpp
  LIBS mmt::master)
