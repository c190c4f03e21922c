liquefy_test(NAME dem SOURCES test_contact_law.cpp test_protocol.cpp test_vtk_output.cpp DEPS liquefy::dem)
