masa_library(array_geometry SOURCES src/array_geometry.cpp DEPS masa::core)
