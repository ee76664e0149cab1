add_subdirectory(masa)
