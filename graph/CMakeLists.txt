add_library(kage_graph OBJECT
  evaluator.cpp
  exec.cpp
  format.cpp
  frames.cpp
  graph.cpp
  node_type.cpp
  param.cpp
  plugins.cpp
  registry.cpp
)
target_include_directories(kage_graph PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(kage_graph PUBLIC kage_core PRIVATE nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
# The installed group library, relative to the installed libkage (graph/format.cpp).
file(RELATIVE_PATH KAGE_INSTALLED_LIBRARY_DIR /prefix/${CMAKE_INSTALL_LIBDIR} /prefix/${CMAKE_INSTALL_DATADIR}/kage/nodes)
target_compile_definitions(kage_graph PRIVATE KAGE_LIBRARY_DIR="${KAGE_LIBRARY_DIR}"
  KAGE_INSTALLED_LIBRARY_DIR="${KAGE_INSTALLED_LIBRARY_DIR}")
target_compile_options(kage_graph PRIVATE -Wall -Wextra)

# The public node-testing helper (graph/testing.h), for kage's tests and users' own.
# A shared library beside libkage, so that its own dependencies stay its own (a static one would
# hand OpenImageIO to every project that links it) and a Python module can link it later.
add_library(kage_testing SHARED testing.cpp)
set_target_properties(kage_testing PROPERTIES OUTPUT_NAME kage_testing EXPORT_NAME testing
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
target_link_libraries(kage_testing PUBLIC kage_engine PRIVATE PkgConfig::OpenImageIO)
target_compile_options(kage_testing PRIVATE -Wall -Wextra)
