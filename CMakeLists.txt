cmake_minimum_required(VERSION 3.25)
project(hdm VERSION 0.1.0 DESCRIPTION "Human Dynamic Model: movement analysis in ODE" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Every target, the static hdm library included, is position-independent so that a shared object (the
# Python module) can link the library.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
# The shipped build (RelWithDebInfo) optimizes as Release does (-O3: the calibration's Eigen algebra
# gains about 8% over CMake's default -O2 there) and keeps debug symbols for profiling. Only CMake's
# own default is replaced; flags a user gave with -DCMAKE_CXX_FLAGS_RELWITHDEBINFO=... stay.
if(CMAKE_CXX_FLAGS_RELWITHDEBINFO STREQUAL "-O2 -g -DNDEBUG")
  set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O3 -g -DNDEBUG" CACHE STRING "Flags used by the CXX compiler during RELWITHDEBINFO builds." FORCE)
endif()

option(HDM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(HDM_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(HDM_BUILD_PYTHON "Build the Python module (pybind11, Debian's python3)" ON)
option(HDM_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
option(HDM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HDM_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(HdmHelpers)

find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
# ZeroMQ for hdm stream: libzmq3-dev's library and cppzmq-dev's header, both in the system folders (its
# pkg-config flags would add include folders the stream does not use).
find_library(HDM_ZMQ_LIBRARY zmq REQUIRED)
find_path(HDM_CPPZMQ_INCLUDE_DIR zmq.hpp REQUIRED)
# The batch catalog (src/hdm/batch): SQLite (libsqlite3-dev) and PostgreSQL's libpq (libpq-dev), linked by
# their libraries' paths, as ZeroMQ.
find_library(HDM_SQLITE_LIBRARY sqlite3 REQUIRED)
find_path(HDM_SQLITE_INCLUDE_DIR sqlite3.h REQUIRED)
find_library(HDM_PQ_LIBRARY pq REQUIRED)
find_path(HDM_PQ_INCLUDE_DIR libpq-fe.h PATH_SUFFIXES postgresql REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)
find_package(EXPAT REQUIRED)  # XML for the OpenSim model reader (io/xml_tree.h)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)  # hdm view's server (the CLI only)

if(HDM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(src)
include(HdmInstall)
if(HDM_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(HDM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HDM_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(HDM_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
