# Other programs (rsvg-convert, the PESQ backends, tmux, the coordinator's agents) run from
# argument vectors through libs/subprocess.
target_link_libraries(masa_cli PUBLIC masa::subprocess)
