# mmt::controlled — the controlled node in named stages, a file each: the command line (controlled_args), the
# source factory, start-up and announcement (startup), the IDL mapping (wire), acquisition and its preprocessing
# window (preprocess_window), the tracking step, status and summary (report), the teleoperation wiring (teleop)
# and the run over them (controlled_node); its view, and mmt-controlled, a thin main over it. Does not link eval.
add_library(mmt_controlled STATIC controlled_node.cpp controlled_args.cpp source_factory.cpp startup.cpp wire.cpp
                                  acquisition.cpp preprocess_window.cpp tracking_step.cpp report.cpp teleop.cpp
                                  view.cpp)
add_library(mmt::controlled ALIAS mmt_controlled)
target_include_directories(mmt_controlled PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mmt_controlled PUBLIC mmt::sensing mmt::sim mmt::tracking mmt::slave mmt::view
                                     PRIVATE mmt::warnings)
add_executable(mmt-controlled main.cpp)
target_link_libraries(mmt-controlled PRIVATE mmt::controlled mmt::warnings)
