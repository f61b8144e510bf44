add_executable(make_character make_character.cpp)
target_link_libraries(make_character PRIVATE PkgConfig::OpenImageIO)
target_compile_options(make_character PRIVATE -Wall -Wextra)
