cmake_minimum_required(VERSION 3.25)
project(liquefy VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(LIQUEFY_WERROR "Treat warnings as errors" OFF)
option(LIQUEFY_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(LIQUEFY_BUILD_TESTS "Build the unit tests" ON)
option(LIQUEFY_BUILD_BENCH "Build the benchmarks" ON)
option(LIQUEFY_FUZZ "Build the libFuzzer targets (fuzz/; clang only, see the fuzz preset)" OFF)
option(LIQUEFY_BUILD_PYTHON "Build the Python module (python/liquefy) when Python and pybind11 are found" ON)

if(LIQUEFY_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "LIQUEFY_FUZZ needs clang (libFuzzer): cmake --preset fuzz")
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(LiquefyModule)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Threads REQUIRED)

# The Python module `liquefy` (src/python, python/liquefy): built when Debian's interpreter and
# pybind11 are present, for /usr/bin/python3 unless Python_EXECUTABLE says otherwise (a pyenv
# `python3` first on PATH has neither Debian's numpy nor its ABI guarantees). The module's
# static libraries are then position-independent (liquefy_module); hidden visibility keeps
# their code as direct as in an executable (no interposable symbols, no GOT indirection).
set(LIQUEFY_PYTHON OFF)
if(LIQUEFY_BUILD_PYTHON AND NOT LIQUEFY_SANITIZE AND NOT LIQUEFY_FUZZ)
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python 3.9 COMPONENTS Interpreter Development.Module OPTIONAL_COMPONENTS Development.Embed)
  if(Python_FOUND)
    set(PYBIND11_FINDPYTHON ON)
    find_package(pybind11 2.6 CONFIG QUIET)
  endif()
  if(Python_FOUND AND pybind11_FOUND)
    set(LIQUEFY_PYTHON ON)
    message(STATUS "Python module: building for ${Python_EXECUTABLE} (pybind11 ${pybind11_VERSION})")
  else()
    message(STATUS "Python module: not built (needs python3-dev and pybind11-dev; scripts/setup installs them)")
  endif()
endif()

# The version string and git hash are baked into every run manifest.
execute_process(COMMAND git rev-parse --short=12 HEAD
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  OUTPUT_VARIABLE LIQUEFY_GIT_HASH OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT LIQUEFY_GIT_HASH)
  set(LIQUEFY_GIT_HASH "unknown")
endif()
configure_file(cmake/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/liquefy/version.hpp @ONLY)

if(LIQUEFY_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

add_subdirectory(src)
if(LIQUEFY_PYTHON)
  add_subdirectory(src/python)
endif()

if(LIQUEFY_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(LIQUEFY_FUZZ)
  add_subdirectory(fuzz)
endif()
if(LIQUEFY_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
