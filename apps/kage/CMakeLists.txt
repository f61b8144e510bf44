add_library(kage_render STATIC render.cpp manifest.cpp farm.cpp freeze.cpp slurm.cpp process.cpp)
# Position-independent: the Python module links it into a shared object.
set_target_properties(kage_render PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(kage_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(kage_render PUBLIC kage_engine PRIVATE nlohmann_json::nlohmann_json TBB::tbb PkgConfig::OpenImageIO)
target_compile_options(kage_render PRIVATE -Wall -Wextra)

add_executable(kage main.cpp)
target_link_libraries(kage PRIVATE kage_render CLI11::CLI11 nlohmann_json::nlohmann_json TBB::tbb)
target_compile_options(kage PRIVATE -Wall -Wextra)
