# Running other programs from argument vectors (never a shell): ffmpeg, rsvg-convert, the PESQ
# backends, tmux, the coordinator's agents.
masa_library(subprocess SOURCES src/subprocess.cpp)
