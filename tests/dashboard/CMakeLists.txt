# The page in a browser: only when it is built in (MASA_DASHBOARD_PAGE, dashboard/CMakeLists.txt).
if(MASA_DASHBOARD_PAGE)
pkg_check_modules(LIBPNG REQUIRED IMPORTED_TARGET libpng)
masa_test(test_dashboard
  SOURCES test_dashboard.cpp
  DEPS nlohmann_json::nlohmann_json PkgConfig::LIBPNG
  LABELS integration
  TIMEOUT 120)
target_compile_definitions(test_dashboard PRIVATE MASA_BINARY="$<TARGET_FILE:masa>")
add_dependencies(test_dashboard masa)
endif()

# Live mode: messages published over DDS (loopback only) reach the page's event stream.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
masa_test(test_dashboard_dds
  SOURCES test_dashboard_dds.cpp
  DEPS masa::dds masa::runtime masa::subprocess PkgConfig::HTTPLIB
  LABELS integration
  TIMEOUT 60)
target_include_directories(test_dashboard_dds PRIVATE "${PROJECT_SOURCE_DIR}/tests/live")
target_compile_definitions(test_dashboard_dds PRIVATE MASA_BINARY="$<TARGET_FILE:masa>")
add_dependencies(test_dashboard_dds masa)

# The server's limits (history, Host check, stream count) in-process.
masa_test(test_dashboard_server
  SOURCES test_dashboard_server.cpp
  DEPS masa::dashboard PkgConfig::HTTPLIB
  LABELS integration
  TIMEOUT 60)
