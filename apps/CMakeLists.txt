add_subdirectory(kage)
add_subdirectory(kage-view)
