masa_library(core SOURCES src/angles.cpp)
