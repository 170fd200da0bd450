cmake_minimum_required(VERSION 3.16)
# C is enabled because Debian's PCLConfig pulls in VTK, whose targets need MPI::MPI_C.
if(POLICY CMP0110)
  cmake_policy(SET CMP0110 NEW)  # test names with spaces and colons
endif()
project(dishload VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Learn to load the dishwasher: perception, point-cloud rigid-body simulation, placement learning")

if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(DISHLOAD_TOP_LEVEL ON)
else()
  set(DISHLOAD_TOP_LEVEL OFF)
endif()

option(DISHLOAD_WERROR "Treat compiler warnings as errors" OFF)
option(DISHLOAD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DISHLOAD_BUILD_TESTS "Build the test suite" ${DISHLOAD_TOP_LEVEL})
option(DISHLOAD_BUILD_APPS "Build the command-line apps" ${DISHLOAD_TOP_LEVEL})
option(DISHLOAD_BUILD_BENCH "Build the benchmarks" ${DISHLOAD_TOP_LEVEL})

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(DishloadCompilerOptions)
include(DishloadDependencies)
include(GNUInstallDirs)

add_subdirectory(src)
if(DISHLOAD_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(DISHLOAD_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(DISHLOAD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

include(DishloadInstall)
