liquefy_test(NAME dem SOURCES test_contact_law.cpp DEPS liquefy::dem)
