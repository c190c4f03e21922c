# liquefy_app: the command registry and the run lifecycle (runner), a library so the tests can
# drive the runner with their own test-only commands.
set(LIQUEFY_APP_LIBS liquefy::core liquefy::material liquefy::io)
foreach(module lab calibrate dem continuum)
  if(TARGET liquefy_${module})
    list(APPEND LIQUEFY_APP_LIBS liquefy::${module})
  endif()
endforeach()
liquefy_module(NAME app
  SOURCES command.cpp runner.cpp
  DEPS liquefy::core liquefy::io CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json
       tomlplusplus::tomlplusplus)

# Every cmd_<name>.cpp is one subcommand that registers itself (see command.hpp). They form an
# object library, linked object by object into the executable and the Python module (never
# through an archive), so their static registrars are never dropped.
file(GLOB LIQUEFY_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_library(liquefy_commands OBJECT ${LIQUEFY_COMMAND_SOURCES})
target_link_libraries(liquefy_commands PUBLIC liquefy::app ${LIQUEFY_APP_LIBS} CLI11::CLI11
  fmt::fmt nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
target_compile_definitions(liquefy_commands PRIVATE LIQUEFY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
liquefy_apply_flags(liquefy_commands)
liquefy_python_ready(liquefy_commands)
add_executable(liquefy main.cpp)
target_link_libraries(liquefy PRIVATE liquefy_commands)
target_compile_definitions(liquefy PRIVATE LIQUEFY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
liquefy_apply_flags(liquefy)
