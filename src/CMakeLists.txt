add_subdirectory(core)
add_subdirectory(material)
add_subdirectory(app)
