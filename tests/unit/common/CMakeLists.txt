mmt_unit_test(common_unit_tests
  SOURCES cli_test.cpp convert_test.cpp dds_log_test.cpp geometry_test.cpp histogram_test.cpp lockfree_test.cpp netem_test.cpp participant_test.cpp rate_loop_test.cpp
          qos_check_test.cpp signals_test.cpp
          validate_test.cpp worker_pool_test.cpp
  LIBS mmt::common)
