cmake_minimum_required(VERSION 3.25)
project(slosh VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Every dependency is a Debian 12 package (tools/install-deps.sh); nothing is fetched at build time.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(embree 3 REQUIRED)
find_package(assimp REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(OpenMP REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(toml11 REQUIRED)

# Warnings live in an interface target, not in global flags.
add_library(slosh_warnings INTERFACE)
target_compile_options(slosh_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-unknown-pragmas)

# Dependency direction: core <- geometry <- engine <- scene, output <- render <- app.
add_subdirectory(core)
add_subdirectory(geometry)
add_subdirectory(engine)
add_subdirectory(scene)
add_subdirectory(output)
add_subdirectory(render)
add_subdirectory(app)

option(SLOSH_BUILD_TESTS "Build the Catch2 test suite" ON)
if(SLOSH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
