# mmt::eval — evaluation against ground truth (metrics, the evaluation runner) and mmt-track-eval. The only room
# besides sim that meets the truth on purpose.
add_library(mmt_eval STATIC metrics.cpp track_eval.cpp)
add_library(mmt::eval ALIAS mmt_eval)
target_include_directories(mmt_eval PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mmt_eval PUBLIC mmt::tracking mmt::sim mmt::sensing PRIVATE mmt::warnings)
add_executable(mmt-track-eval track_eval_main.cpp)
target_link_libraries(mmt-track-eval PRIVATE mmt::eval mmt::warnings)
