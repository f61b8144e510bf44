add_library(kage_nodes OBJECT
  alpha_simplify.cpp
  occluder_shape.cpp
  blur.cpp
  builtins.cpp
  cdl.cpp
  checker.cpp
  clamp.cpp
  color_space.cpp
  boundary_line.cpp
  composite.cpp
  constant.cpp
  crop.cpp
  depth_composite.cpp
  dilate.cpp
  edge_blur.cpp
  frame_hold.cpp
  frame_range.cpp
  generator.cpp
  ramp.cpp
  read.cpp
  retime.cpp
  grade.cpp
  invert.cpp
  premultiply.cpp
  saturation.cpp
  merge.cpp
  multiplane.cpp
  reformat.cpp
  resample.cpp
  shadow_geometry.cpp
  shadow_map.cpp
  shadow_cast.cpp
  shadow_map_project.cpp
  shadow_receivers.cpp
  shadow_scene.cpp
  shape.cpp
  shuffle.cpp
  switch.cpp
  time_offset.cpp
  tint.cpp
  transform.cpp
  unpremultiply.cpp
  write.cpp
)
target_include_directories(kage_nodes PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(kage_nodes PUBLIC kage_graph glm::glm PRIVATE PkgConfig::OpenImageIO PkgConfig::OpenColorIO)
target_compile_options(kage_nodes PRIVATE -Wall -Wextra)
