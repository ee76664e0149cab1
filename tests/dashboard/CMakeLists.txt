pkg_check_modules(LIBPNG REQUIRED IMPORTED_TARGET libpng)
masa_test(test_dashboard
  SOURCES test_dashboard.cpp
  DEPS nlohmann_json::nlohmann_json PkgConfig::LIBPNG
  LABELS integration
  TIMEOUT 120)
target_compile_definitions(test_dashboard PRIVATE MASA_BINARY="$<TARGET_FILE:masa>")
add_dependencies(test_dashboard masa)
