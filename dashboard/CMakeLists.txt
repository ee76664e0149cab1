# The dashboard (`masa dashboard`, `masa coord --dashboard`, `masa run --dashboard`): an HTTP
# server on cpp-httplib (Debian libcpp-httplib-dev) streaming a run's or the live agents' (over
# DDS) messages to the page in web/, whose files are embedded in the library. uPlot comes from
# npm; scripts/setup.sh runs `npm ci` in dashboard/web.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(Threads REQUIRED)
set(MASA_WEB_DIR "${CMAKE_CURRENT_SOURCE_DIR}/web")
# The page's plotting library (uPlot) is the only thing the build takes from npm: with the page
# off, the core builds from Debian packages alone and the server still streams /events.
if(MASA_DASHBOARD_PAGE)
  set(MASA_UPLOT_DIR "${MASA_WEB_DIR}/node_modules/uplot/dist")
  if(NOT EXISTS "${MASA_UPLOT_DIR}/uPlot.iife.min.js")
    message(FATAL_ERROR "uPlot is not installed in ${MASA_WEB_DIR}/node_modules: run scripts/setup.sh (it runs npm ci "
                        "there), or configure with -DMASA_DASHBOARD_PAGE=OFF to build without the dashboard's page")
  endif()
  set(MASA_WEB_FILES
    "index.html=${MASA_WEB_DIR}/index.html"
    "dashboard.js=${MASA_WEB_DIR}/dashboard.js"
    "dashboard.css=${MASA_WEB_DIR}/dashboard.css"
    "uPlot.iife.min.js=${MASA_UPLOT_DIR}/uPlot.iife.min.js"
    "uPlot.min.css=${MASA_UPLOT_DIR}/uPlot.min.css")
else()
  set(MASA_WEB_FILES "index.html=${MASA_WEB_DIR}/without_page.html")
endif()
set(MASA_WEB_DEPENDS "")
foreach(entry IN LISTS MASA_WEB_FILES)
  string(REGEX REPLACE "^[^=]*=" "" path "${entry}")
  list(APPEND MASA_WEB_DEPENDS "${path}")
endforeach()
string(REPLACE ";" "\\;" MASA_WEB_FILES_ARG "${MASA_WEB_FILES}")
add_custom_command(
  OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp"
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp -DNAMESPACE=masa::dashboard::web
          "-DFILES=${MASA_WEB_FILES_ARG}" -P "${CMAKE_SOURCE_DIR}/cmake/EmbedFiles.cmake"
  DEPENDS ${MASA_WEB_DEPENDS} "${CMAKE_SOURCE_DIR}/cmake/EmbedFiles.cmake"
  COMMENT "Embedding the dashboard's web assets")
masa_library(dashboard
  SOURCES src/dashboard_server.cpp "${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp"
  DEPS masa::runtime nlohmann_json::nlohmann_json  # runtime: its ConfigError is what start() and replay throw
  PRIVATE_DEPS masa::report masa::scene_truth masa::dds PkgConfig::HTTPLIB Threads::Threads)
