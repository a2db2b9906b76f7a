# mmt::controlled — the controlled node in named stages (start-up and initial poses, announcement, acquisition,
# the tracking step, status, summary), its view, and mmt-controlled, a thin main over it. Does not link eval.
add_library(mmt_controlled STATIC controlled_node.cpp view.cpp)
add_library(mmt::controlled ALIAS mmt_controlled)
target_include_directories(mmt_controlled PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mmt_controlled PUBLIC mmt::sensing mmt::sim mmt::tracking mmt::slave mmt::view
                                     PRIVATE mmt::warnings)
add_executable(mmt-controlled main.cpp)
target_link_libraries(mmt-controlled PRIVATE mmt::controlled mmt::warnings)
