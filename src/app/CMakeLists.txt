add_executable(liquefy main.cpp)
target_link_libraries(liquefy PRIVATE liquefy::core liquefy::material CLI11::CLI11 fmt::fmt)
target_include_directories(liquefy PRIVATE ${PROJECT_BINARY_DIR}/generated)
liquefy_apply_flags(liquefy)
