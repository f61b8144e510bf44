add_library(kage_graph STATIC
  evaluator.cpp
  exec.cpp
  format.cpp
  frames.cpp
  graph.cpp
  node_type.cpp
  param.cpp
  registry.cpp
)
target_include_directories(kage_graph PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(kage_graph PUBLIC kage_core PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(kage_graph PRIVATE KAGE_LIBRARY_DIR="${KAGE_LIBRARY_DIR}")
target_compile_options(kage_graph PRIVATE -Wall -Wextra)

# The public node-testing helper (graph/testing.h), for kage's tests and users' own.
add_library(kage_testing STATIC testing.cpp)
target_link_libraries(kage_testing PUBLIC kage_nodes PRIVATE PkgConfig::OpenImageIO)
target_compile_options(kage_testing PRIVATE -Wall -Wextra)
