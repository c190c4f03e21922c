# Modules in dependency order; a module folder joins the build when it has a CMakeLists.txt.
foreach(module core io material lab calibrate dem continuum)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
add_subdirectory(app)
