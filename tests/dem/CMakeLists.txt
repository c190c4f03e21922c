liquefy_test(NAME dem SOURCES test_contact_law.cpp test_protocol.cpp DEPS liquefy::dem)
