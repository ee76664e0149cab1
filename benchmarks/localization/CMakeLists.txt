masa_benchmark(bench_localization
  SOURCES bench_sound_localizer.cpp ${CMAKE_SOURCE_DIR}/tests/localization/far_field.cpp
  DEPS masa::localization masa::core masa::array_geometry)
target_include_directories(bench_localization PRIVATE ${CMAKE_SOURCE_DIR}/tests/localization)
