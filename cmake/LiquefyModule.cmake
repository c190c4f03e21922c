# One static library per module, with the project's warnings and sanitizers applied.
function(liquefy_apply_flags target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
    -Wno-sign-conversion
    -Wno-missing-field-initializers)  # C++20 designated initializers omit fields on purpose
  if(LIQUEFY_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(LIQUEFY_FUZZ)
    # ASan + UBSan, plus coverage for libFuzzer in every target (the fuzz targets link
    # -fsanitize=fuzzer, its main; the tests run instrumented code without it).
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link,address,undefined
      -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  elseif(LIQUEFY_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
      -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()

# liquefy_module(NAME core SOURCES a.cpp b.cpp DEPS Eigen3::Eigen)
# creates the static library liquefy_<NAME> whose headers are included as "<NAME>/x.hpp".
function(liquefy_module)
  cmake_parse_arguments(M "" "NAME" "SOURCES;DEPS" ${ARGN})
  add_library(liquefy_${M_NAME} STATIC ${M_SOURCES})
  add_library(liquefy::${M_NAME} ALIAS liquefy_${M_NAME})
  target_include_directories(liquefy_${M_NAME} PUBLIC ${PROJECT_SOURCE_DIR}/src
    ${PROJECT_BINARY_DIR}/generated)
  target_link_libraries(liquefy_${M_NAME} PUBLIC ${M_DEPS})
  liquefy_apply_flags(liquefy_${M_NAME})
  liquefy_python_ready(liquefy_${M_NAME})
endfunction()

# Libraries the Python module links (LIQUEFY_PYTHON) are position-independent with hidden
# visibility: their code stays as direct as in an executable (nothing interposable, no GOT),
# and executables and tests keep their flags.
function(liquefy_python_ready target)
  if(LIQUEFY_PYTHON)
    set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON
      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  endif()
endfunction()

# liquefy_test(NAME core SOURCES test_a.cpp DEPS liquefy::core)
# one GoogleTest executable per module; each TEST becomes a ctest entry.
function(liquefy_test)
  cmake_parse_arguments(T "" "NAME;TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(test_${T_NAME} ${T_SOURCES})
  target_link_libraries(test_${T_NAME} PRIVATE ${T_DEPS} GTest::gtest GTest::gtest_main)
  liquefy_apply_flags(test_${T_NAME})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  # Suites or tests named Long* are long validations: `make validate` runs them, ctest doesn't.
  gtest_discover_tests(test_${T_NAME}
    TEST_FILTER "-Long*:*.Long*"
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    PROPERTIES TIMEOUT ${T_TIMEOUT} LABELS "${T_NAME};${T_LABELS}"
    # One variable only: gtest_discover_tests splits a list value into separate properties.
    # Tests that need build outputs get their paths as compile definitions instead.
    ENVIRONMENT "LIQUEFY_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    DISCOVERY_TIMEOUT 60)
endfunction()
