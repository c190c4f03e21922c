liquefy_test(NAME material SOURCES test_linear_elastic.cpp DEPS liquefy::material)
