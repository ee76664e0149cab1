# Room simulation (docs/design.md §6.1): image sources in shoebox rooms, FFT convolution, moving
# sources, diffuse and sensor noise, scene rendering and the random scene generator. Pure:
# plain structs in, samples out; YAML and files live in scenes/.
masa_library(sim
  SOURCES
    src/room.cpp
    src/image_source.cpp
    src/decay.cpp
    src/rt60_fit.cpp
    src/convolution.cpp
    src/noise.cpp
    src/test_signals.cpp
    src/trajectory.cpp
    src/scene.cpp
    src/random_scene.cpp
  DEPS masa::core masa::array_geometry masa::dsp
  PRIVATE_DEPS Eigen3::Eigen)
