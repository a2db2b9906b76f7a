mmt_unit_test(master_unit_tests
  SOURCES haptic_proxy_test.cpp physics_world_test.cpp sim_device_test.cpp
  LIBS mmt::master)
