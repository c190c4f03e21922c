# The DEM engine needs core only; the case-file front end (case_reader.cpp) also needs io.
set(LIQUEFY_DEM_SOURCES contact_law.cpp simulation.cpp)
liquefy_module(NAME dem SOURCES ${LIQUEFY_DEM_SOURCES} DEPS liquefy::core OpenMP::OpenMP_CXX)
target_compile_options(liquefy_dem PRIVATE -O3)
