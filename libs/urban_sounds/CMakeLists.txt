# Seeded urban-sound synthesizers (car horn, siren, dog bark, gun shot, drilling, engine idling).
masa_library(urban_sounds SOURCES src/urban_sounds.cpp)
