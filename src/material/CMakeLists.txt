liquefy_module(NAME material
  SOURCES linear_elastic.cpp material.cpp
  DEPS liquefy::core)
