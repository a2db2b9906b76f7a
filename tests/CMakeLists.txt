# Tests: unit/ mirrors the source tree (one gtest binary per library), integration/ runs the real executables
# as separate processes over DDS, bench/ prints figures (never pass/fail on timing).
find_package(GTest REQUIRED)
include(GoogleTest)

add_library(mmt_test_support STATIC support/alloc_counter.cpp support/process.cpp)
target_include_directories(mmt_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mmt_test_support PUBLIC GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json PRIVATE mmt::warnings)

# Directory with the real Kinect frames and meshes; tests skip cleanly when it is absent.
set(MMT_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Optional real data (skipped when absent)")

function(mmt_unit_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} mmt_test_support mmt::warnings)
  target_compile_definitions(${name} PRIVATE MMT_SHARED_DATA_DIR="${MMT_SHARED_DATA_DIR}"
                                             MMT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
endfunction()

add_subdirectory(unit/common)
add_subdirectory(unit/controlled)
add_subdirectory(unit/master)
add_subdirectory(integration)
add_subdirectory(bench)
