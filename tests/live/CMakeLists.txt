# Live executor, JACK clients and the coordinator. Tests labelled needs_jack start their own
# `jackd -d dummy -r 48000 -p 1024` on a private server name (live_test_support.hpp).
masa_test(live_executor_test SOURCES live_executor_test.cpp DEPS masa::live masa_test_agents masa_agents masa_test_allocation_counter LABELS needs_jack TIMEOUT 120)
target_include_directories(live_executor_test PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
masa_test(live_coord_test SOURCES coord_test.cpp DEPS PkgConfig::JACK PkgConfig::HTTPLIB masa::audio_io LABELS needs_jack TIMEOUT 300)
target_include_directories(live_coord_test PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_definitions(live_coord_test PRIVATE MASA_TEST_HOST="$<TARGET_FILE:masa_test_host>")
add_dependencies(live_coord_test masa_test_host)
# The whole DOACorrection set live, in one process and as one process per agent, against the
# offline run of a 20-s paper scene (about 50 s: the scene is played in real time twice). Run
# alone: the dummy JACK driver is not real-time scheduled, and with the other tests beside it on
# 2 cores it misses periods (xruns) that are not the agents' doing.
masa_test(live_doacorrection_test SOURCES doacorrection_live_test.cpp DEPS masa::dds masa::core nlohmann_json::nlohmann_json
          LABELS needs_jack TIMEOUT 400 RUN_SERIAL)
target_include_directories(live_doacorrection_test PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_definitions(live_doacorrection_test PRIVATE MASA_BINARY="$<TARGET_FILE:masa>")
add_dependencies(live_doacorrection_test masa)
# Brute and BruteMix under `masa coord` (about 2 × 40 s); alone for the same reason.
masa_test(live_brute_test SOURCES brute_live_test.cpp DEPS masa::dds masa::core LABELS needs_jack TIMEOUT 300 RUN_SERIAL)
target_include_directories(live_brute_test PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_definitions(live_brute_test PRIVATE MASA_BINARY="$<TARGET_FILE:masa>")
add_dependencies(live_brute_test masa)
