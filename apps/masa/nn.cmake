# masa convert-demucs: the torch checkpoint reader and the Demucs converter.
target_link_libraries(masa_cli PUBLIC masa::enhancement)
