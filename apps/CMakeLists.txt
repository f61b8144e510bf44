add_subdirectory(kage)
