cmake_minimum_required(VERSION 3.25)
project(amsys VERSION 0.1.0 LANGUAGES C CXX)

# Control system of an aerial manipulator: DOb + Laguerre MPC services over DDS.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(AMSYS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(AMSYS_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

# Warnings are errors for the project's own code; generated vendor code gets its own flags.
set(AMSYS_WARNINGS -Wall -Wextra -Werror)
if(AMSYS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# RelWithDebInfo with line tables only (-g1): backtraces, profiles and sanitizer reports still
# name file and line, and the build is much faster (linalg/src/linalg.cpp: 54 s at -O2 -g, 41 s
# at -O2 -g1; sanitized 251 s at -O2 -g, 109 s at -O1 -g1). Sanitized code at -O1, as the
# sanitizers recommend. A value given on the command line is kept; Debug has full debug info.
if(CMAKE_CXX_FLAGS_RELWITHDEBINFO STREQUAL "-O2 -g -DNDEBUG")
  if(AMSYS_SANITIZE)
    set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O1 -g1 -DNDEBUG")
  else()
    set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O2 -g1 -DNDEBUG")
  endif()
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_package(CycloneDDS 0.10 REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenSSL 3 REQUIRED)  # DDS Security: keystore checks and amsys-security

enable_testing()
include(GoogleTest)

# amsys_add_gtest(NAME LABEL label [SERIAL] [TOOL] [TIMEOUT s] [COST n] SOURCES ... LIBS ...):
# one GoogleTest program whose test cases become separate ctest tests carrying `label` (ctest -L
# label). SERIAL: each case runs alone (timing-sensitive). TOOL: the cases run a command-line
# program and check its output; the program is left out of the sanitized build (amsys_unit_tests;
# the library code it reaches is unit-tested there). COST: ctest starts higher costs first, so
# long cases do not end up as the tail of a parallel run.
function(amsys_add_gtest name)
  cmake_parse_arguments(ARG "SERIAL;TOOL" "LABEL;TIMEOUT;COST" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${AMSYS_WARNINGS})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main Threads::Threads)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  set(props LABELS ${ARG_LABEL} TIMEOUT ${ARG_TIMEOUT})
  if(ARG_SERIAL)
    list(APPEND props RUN_SERIAL TRUE)
  endif()
  if(ARG_COST)
    list(APPEND props COST ${ARG_COST})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 PROPERTIES ${props})
  # The unit-test labels also run under the sanitizers in CI: one target builds just those.
  if(ARG_LABEL MATCHES "^(model|control|util)$" AND NOT ARG_TOOL)
    add_dependencies(amsys_unit_tests ${name})
  endif()
endfunction()
add_custom_target(amsys_unit_tests)

# Each library, service and tool folder brings its own CMakeLists.txt.
foreach(dir
    idl
    common/util
    common/linalg
    common/model
    common/control
    common/estimation
    common/planning
    common/runtime
    common/sim
    common/transport
    services/plant
    services/estimator
    services/planner
    services/controller
    services/supervisor
    tools
    tests)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
