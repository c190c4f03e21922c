# The element-test laboratory: mixed-control driver, standard protocols, cycle metrics.
liquefy_module(NAME lab SOURCES control.cpp driver.cpp metrics.cpp
  DEPS liquefy::core liquefy::material fmt::fmt Threads::Threads)
