foreach(module core io material lab calibrate dem continuum app docs)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
if(LIQUEFY_PYTHON)
  add_subdirectory(python)
endif()

# Formatting is part of the suite: every tracked C++ file as clang-format makes it.
add_test(NAME format.clang_format COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check_format)
set_tests_properties(format.clang_format PROPERTIES LABELS format SKIP_RETURN_CODE 77 TIMEOUT 300)
