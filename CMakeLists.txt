cmake_minimum_required(VERSION 3.22)
project(mmt VERSION 0.1.0 LANGUAGES CXX)

# Model-Mediated Teleoperation: controlled domain (depth camera -> tracking -> DDS) and master domain
# (DDS -> Bullet local model -> 1 kHz haptic proxy -> device). See README.md and ../shared/DESIGN.md.

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

option(MMT_BUILD_TESTS "Build unit, integration and benchmark tests" ON)
# libFuzzer targets for mmt's own parsers (tests/fuzz, ctest label `fuzz`): a separate clang build directory,
# `cmake -S . -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DMMT_FUZZ=ON`. Everything in that build is
# instrumented (libFuzzer coverage, ASan, UBSan).
option(MMT_FUZZ "Build the libFuzzer targets (clang only)" OFF)
if(MMT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MMT_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)

# Warnings live in one INTERFACE target that every first-party target links PRIVATE.
add_library(mmt_warnings INTERFACE)
target_compile_options(mmt_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
  -Wold-style-cast -Wcast-align -Woverloaded-virtual -Wconversion -Wno-sign-conversion)
add_library(mmt::warnings ALIAS mmt_warnings)

# Where the executables look for the default QoS file when neither --qos nor the env var is given.
set(MMT_DEFAULT_QOS_FILE "${CMAKE_CURRENT_SOURCE_DIR}/qos/mmt.xml")

find_package(Bullet REQUIRED MODULE)  # MODULE, not CONFIG: Debian's BulletConfig.cmake is broken

# Double-precision Bullet (Debian ships it beside the float build as libBullet*-float64). In float, GJK
# mis-resolves sphere-vs-box sweeps near box faces (hits reported millimetres inside the box, or none at all),
# which lets the proxy fall through; in double they are exact. BT_USE_DOUBLE_PRECISION must match the libraries,
# and only this library's sources include Bullet, so the definition stays PRIVATE.
find_library(MMT_BULLET_DYNAMICS_F64 BulletDynamics-float64)
find_library(MMT_BULLET_COLLISION_F64 BulletCollision-float64)
find_library(MMT_BULLET_MATH_F64 LinearMath-float64)
if(NOT MMT_BULLET_DYNAMICS_F64 OR NOT MMT_BULLET_COLLISION_F64 OR NOT MMT_BULLET_MATH_F64)
  message(FATAL_ERROR "mmt::master needs double-precision Bullet (libBulletDynamics-float64, "
                      "libBulletCollision-float64, libLinearMath-float64; Debian: libbullet-dev)")
endif()
set(MMT_BULLET_LIBRARIES ${MMT_BULLET_DYNAMICS_F64} ${MMT_BULLET_COLLISION_F64} ${MMT_BULLET_MATH_F64})

add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(common/view)
add_subdirectory(domains/controlled)
add_subdirectory(domains/master)

if(MMT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  if(MMT_FUZZ)
    add_subdirectory(tests/fuzz)
  endif()
endif()
