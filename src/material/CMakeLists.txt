liquefy_module(NAME material
  SOURCES linear_elastic.cpp mohr_coulomb.cpp sanisand.cpp sanisand_table.cpp material.cpp
  DEPS liquefy::core)
