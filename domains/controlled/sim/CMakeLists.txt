# mmt::remote_world — the simulated real environment of the controlled side (Bullet, double precision): the
# boxes the slave pushes and the slave's tool. Bullet stays PRIVATE: remote_world.hpp includes none of it.
add_library(mmt_remote_world STATIC remote_world.cpp)
add_library(mmt::remote_world ALIAS mmt_remote_world)
target_include_directories(mmt_remote_world PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(mmt_remote_world SYSTEM PRIVATE ${BULLET_INCLUDE_DIRS})
target_compile_definitions(mmt_remote_world PRIVATE BT_USE_DOUBLE_PRECISION)
target_link_libraries(mmt_remote_world PUBLIC mmt::common PRIVATE mmt::warnings ${MMT_BULLET_LIBRARIES})
