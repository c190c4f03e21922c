set(LIQUEFY_MATERIAL_TESTS test_linear_elastic.cpp test_sanisand.cpp test_sanisand_properties.cpp
  test_sanisand_features.cpp test_sanisand_accuracy.cpp test_no_allocation.cpp
  test_mohr_coulomb.cpp)
liquefy_test(NAME material SOURCES ${LIQUEFY_MATERIAL_TESTS} DEPS liquefy::material)
