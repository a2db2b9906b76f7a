# libFuzzer targets for the parsers that are ours (configure with clang and -DMMT_FUZZ=ON, see the top level).
# Each runs under ctest (label `fuzz`) for a bounded time on a copy of its committed seed corpus, corpus/<name>/;
# new interesting inputs land in the build directory, never in the source tree.
set(MMT_FUZZ_SECONDS 20 CACHE STRING "ctest -L fuzz: seconds per fuzz target (-max_total_time)")
function(mmt_fuzz_target name)
  cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${F_LIBS} mmt::warnings)
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  set(work ${CMAKE_BINARY_DIR}/fuzz/corpus_${name})
  add_test(NAME fuzz_${name}
    COMMAND sh -c "mkdir -p '${work}' && cp -n '${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}'/* '${work}'/ ; \
exec '$<TARGET_FILE:fuzz_${name}>' -max_total_time=${MMT_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048 \
-artifact_prefix='${CMAKE_BINARY_DIR}/fuzz/${name}-' '${work}'")
  set_tests_properties(fuzz_${name} PROPERTIES LABELS fuzz TIMEOUT 600)
endfunction()

mmt_fuzz_target(netem_spec LIBS mmt::common)
mmt_fuzz_target(cli LIBS mmt::common)
mmt_fuzz_target(motion_file LIBS mmt::sensing)
mmt_fuzz_target(object_library LIBS mmt::sensing)
mmt_fuzz_target(pcd_file LIBS mmt::sensing)
mmt_fuzz_target(mesh_file LIBS mmt::sensing)  # OBJ and PLY through the check, then assimp
# DDS input, one target per received type (fed through the same validation and model code as the executables).
mmt_fuzz_target(dds_objects LIBS mmt::master)
mmt_fuzz_target(dds_poses LIBS mmt::master)
mmt_fuzz_target(dds_slave LIBS mmt::master)
mmt_fuzz_target(dds_operator LIBS mmt::slave)
