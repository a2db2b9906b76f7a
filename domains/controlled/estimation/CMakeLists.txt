# mmt::estimation — the remote world learned at the slave: friction and mass of pushed boxes by recursive least
# squares (FrictionMassEstimator), the push samples it learns from (PushObserver) and the perceptual deadband
# that decides which estimates are worth sending (PerceptualDeadband). Pure computation on common only.
add_library(mmt_estimation STATIC friction_mass.cpp push_observer.cpp deadband.cpp)
add_library(mmt::estimation ALIAS mmt_estimation)
target_include_directories(mmt_estimation PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mmt_estimation PUBLIC mmt::common PRIVATE mmt::warnings)
