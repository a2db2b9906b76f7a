# Integration tests: the real executables as separate processes over DDS (loopback profile, one domain id per
# test). They run one at a time (RUN_SERIAL): they measure a 1 kHz loop on a 2-core machine.
find_package(PNG REQUIRED)  # view_test reads the screenshots
add_executable(integration_tests exit_codes_test.cpp network_test.cpp track_eval_test.cpp two_domains_test.cpp faults_test.cpp
  view_test.cpp hostile_peer_test.cpp teleop_test.cpp lost_tracking_test.cpp
  handover_test.cpp any_object_test.cpp push_faults_test.cpp)
target_link_libraries(integration_tests PRIVATE mmt_test_support mmt::common nlohmann_json::nlohmann_json PNG::PNG
                                                mmt::warnings)
target_compile_definitions(integration_tests PRIVATE
  MMT_CONTROLLED_BIN="$<TARGET_FILE:mmt-controlled>" MMT_MASTER_BIN="$<TARGET_FILE:mmt-master>"
  MMT_TRACK_EVAL_BIN="$<TARGET_FILE:mmt-track-eval>" MMT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MMT_SHARED_DATA_DIR="${MMT_SHARED_DATA_DIR}")
add_dependencies(integration_tests mmt-controlled mmt-master mmt-track-eval)
set_target_properties(integration_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
gtest_discover_tests(integration_tests DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 120)

# DDS Security: the fixture generates a CA, both participants' certificates and the signed governance and
# permissions into the build directory (never into the source tree), plus an independent "rogue" CA.
add_test(NAME security_files
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/make-security.sh ${CMAKE_BINARY_DIR}/security)
add_test(NAME security_files_rogue
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/make-security.sh ${CMAKE_BINARY_DIR}/security-rogue "rogue CA")
set_tests_properties(security_files security_files_rogue PROPERTIES FIXTURES_SETUP mmt_security LABELS security)
add_executable(security_tests security_test.cpp)
target_link_libraries(security_tests PRIVATE mmt_test_support mmt::common nlohmann_json::nlohmann_json mmt::warnings)
target_compile_definitions(security_tests PRIVATE
  MMT_CONTROLLED_BIN="$<TARGET_FILE:mmt-controlled>" MMT_MASTER_BIN="$<TARGET_FILE:mmt-master>"
  MMT_SOURCE_DIR="${PROJECT_SOURCE_DIR}" MMT_SECURITY_DIR="${CMAKE_BINARY_DIR}/security"
  MMT_SECURITY_ROGUE_DIR="${CMAKE_BINARY_DIR}/security-rogue")
add_dependencies(security_tests mmt-controlled mmt-master)
set_target_properties(security_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
gtest_discover_tests(security_tests DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 120 FIXTURES_REQUIRED mmt_security)

# Two hosts in one machine (network namespaces on a bridge): the LAN profile with multicast discovery at 40 ms
# each way, the WAN profile through a Discovery Server at 40 and 250 ms. Skipped (77) without CAP_NET_ADMIN.
foreach(run lan:40 wan:40 wan:250)
  string(REPLACE ":" ";" parts ${run})
  list(GET parts 0 mode)
  list(GET parts 1 delay)
  set(name Hosts.${mode}_profile_streams_between_two_namespaces_at_${delay}ms)
  add_test(NAME ${name}
    COMMAND ${CMAKE_COMMAND} -E env DELAY_MS=${delay}
            ${PROJECT_SOURCE_DIR}/tests/hosts/two_hosts.sh ${mode} $<TARGET_FILE_DIR:mmt-master> ${PROJECT_SOURCE_DIR})
  set_tests_properties(${name} PROPERTIES LABELS "integration;hosts" RUN_SERIAL TRUE TIMEOUT 90 SKIP_RETURN_CODE 77)
endforeach()
# DDS Security across the hosts: the secured pair streams; an unsecured master on the third namespace gets nothing.
add_test(NAME Hosts.secured_pair_streams_between_namespaces_and_an_unsecured_host_gets_nothing
  COMMAND ${CMAKE_COMMAND} -E env DELAY_MS=40
          ${PROJECT_SOURCE_DIR}/tests/hosts/two_hosts.sh secure $<TARGET_FILE_DIR:mmt-master> ${PROJECT_SOURCE_DIR}
          ${CMAKE_BINARY_DIR}/security)
set_tests_properties(Hosts.secured_pair_streams_between_namespaces_and_an_unsecured_host_gets_nothing PROPERTIES
  LABELS "integration;hosts;security" RUN_SERIAL TRUE TIMEOUT 90 SKIP_RETURN_CODE 77 FIXTURES_REQUIRED mmt_security)

# First use (issue 25): bad input a new user types or feeds in is refused at once (exit 2); one short teleop run.
add_executable(first_use_tests first_use_test.cpp)
target_link_libraries(first_use_tests PRIVATE mmt_test_support mmt::warnings)
target_compile_definitions(first_use_tests PRIVATE
  MMT_CONTROLLED_BIN="$<TARGET_FILE:mmt-controlled>" MMT_MASTER_BIN="$<TARGET_FILE:mmt-master>"
  MMT_TRACK_EVAL_BIN="$<TARGET_FILE:mmt-track-eval>" MMT_BENCH_PREPROCESS_BIN="$<TARGET_FILE:mmt-bench-preprocess>"
  MMT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(first_use_tests mmt-controlled mmt-master mmt-track-eval mmt-bench-preprocess)
set_target_properties(first_use_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
gtest_discover_tests(first_use_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 120)
