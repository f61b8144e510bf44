add_library(kage_core OBJECT
  cache.cpp
  colour.cpp
  curve.cpp
  distance.cpp
  files.cpp
  gaussian.cpp
  hash.cpp
  image.cpp
  image_io.cpp
  image_layers.cpp
  parallel.cpp
  pixel_memory.cpp
)
target_include_directories(kage_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(kage_core
  PUBLIC TBB::tbb TBB::tbbmalloc
  PRIVATE PkgConfig::OpenImageIO PkgConfig::OpenColorIO)
target_compile_options(kage_core PRIVATE -Wall -Wextra)
