# Integration tests: the real executables as separate processes over DDS (loopback profile, one domain id per
# test). They run one at a time (RUN_SERIAL): they measure a 1 kHz loop on a 2-core machine.
add_executable(integration_tests exit_codes_test.cpp network_test.cpp two_domains_test.cpp)
target_link_libraries(integration_tests PRIVATE mmt_test_support nlohmann_json::nlohmann_json mmt::warnings)
target_compile_definitions(integration_tests PRIVATE
  MMT_CONTROLLED_BIN="$<TARGET_FILE:mmt-controlled>" MMT_MASTER_BIN="$<TARGET_FILE:mmt-master>"
  MMT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(integration_tests mmt-controlled mmt-master)
set_target_properties(integration_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
gtest_discover_tests(integration_tests DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 120)
