liquefy_test(NAME material
  SOURCES test_linear_elastic.cpp test_sanisand.cpp
  DEPS liquefy::material)
