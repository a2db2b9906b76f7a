mmt_unit_test(master_unit_tests
  SOURCES haptic_loop_test.cpp haptic_proxy_test.cpp physics_world_test.cpp pose_gate_test.cpp network_input_test.cpp
          devices/falcon_test.cpp devices/sim_device_test.cpp devices/spacemouse_test.cpp
  LIBS mmt::master)
