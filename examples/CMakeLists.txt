add_executable(make_character make_character.cpp)
target_link_libraries(make_character PRIVATE PkgConfig::OpenImageIO CLI11::CLI11)
target_compile_options(make_character PRIVATE -Wall -Wextra)

# The stairs plate and its depth for examples/stairs.kage.
add_executable(make_stairs make_stairs.cpp)
target_link_libraries(make_stairs PRIVATE PkgConfig::OpenImageIO CLI11::CLI11)
target_compile_options(make_stairs PRIVATE -Wall -Wextra)

# A user's own node type as a plugin, tested with the public node-testing helper: the project
# in custom_node/ builds against the installed SDK (tests/sdk/ checks that), and here against the
# tree, so that kage's own tests can load it.
set(EXPOSURE_TESTS ${KAGE_BUILD_TESTS})
set(EXPOSURE_TEST_PREFIX "examples.")
add_subdirectory(custom_node)
