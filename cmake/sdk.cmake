# The SDK's public headers: what a node type, its test, a plugin and a pipeline program need, and
# what those include. Everything else in core/, graph/ and nodes/ stays private to the engine.
# Installed as <kage/core/...>, <kage/graph/...> and <kage/plugin.h> (cmake/install.cmake).
set(KAGE_PUBLIC_HEADERS
  core/box.h core/cache.h core/curve.h core/error.h core/hash.h core/image.h core/parallel.h
  core/pixel_memory.h
  graph/evaluator.h graph/exec.h graph/format.h graph/graph.h graph/node_type.h graph/param.h
  graph/plugins.h graph/registry.h graph/testing.h)

# The same <kage/...> names in the build tree, as links to the sources: kage's own plugins and the
# example build with the includes a user writes, and can reach no header the SDK does not install.
set(KAGE_SDK_INCLUDE ${CMAKE_BINARY_DIR}/sdk-include)
file(REMOVE_RECURSE ${KAGE_SDK_INCLUDE})
foreach(header ${KAGE_PUBLIC_HEADERS})
  get_filename_component(dir ${header} DIRECTORY)
  file(MAKE_DIRECTORY ${KAGE_SDK_INCLUDE}/kage/${dir})
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${header} ${KAGE_SDK_INCLUDE}/kage/${header} SYMBOLIC)
endforeach()
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/graph/plugin.h ${KAGE_SDK_INCLUDE}/kage/plugin.h SYMBOLIC)
target_include_directories(kage_engine INTERFACE $<BUILD_INTERFACE:${KAGE_SDK_INCLUDE}>)

# The names a project outside the tree links (kage::kage, kage::testing), inside it too.
add_library(kage::kage ALIAS kage_engine)
add_library(kage::testing ALIAS kage_testing)
