pkg_check_modules(LIBPNG REQUIRED IMPORTED_TARGET libpng)
masa_test(test_run_report
  SOURCES test_run_report.cpp
  DEPS nlohmann_json::nlohmann_json PkgConfig::LIBPNG
  LABELS integration)
target_compile_definitions(test_run_report PRIVATE MASA_BINARY="$<TARGET_FILE:masa>")
add_dependencies(test_run_report masa)
