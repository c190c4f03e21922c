# The user docs' code blocks run (README.md, docs/*.md; not docs/studies/): TOML parsed,
# `toml case` blocks run, `console` blocks run and their output compared, Python and C++
# compiled, `liquefy` subcommands and examples/ paths checked (check_doc_blocks.py says how).
get_target_property(LIQUEFY_EIGEN_INCLUDES Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
add_test(NAME docs.code_blocks
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_doc_blocks.py
    --liquefy $<TARGET_FILE:liquefy> --source ${PROJECT_SOURCE_DIR}
    --cxx ${CMAKE_CXX_COMPILER} --include ${PROJECT_SOURCE_DIR}/src
    --include ${PROJECT_BINARY_DIR}/generated --include ${LIQUEFY_EIGEN_INCLUDES})
set_tests_properties(docs.code_blocks PROPERTIES LABELS docs TIMEOUT 600
  ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg")
