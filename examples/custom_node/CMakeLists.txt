# Exposure, a user's own node type, shipped as a kage plugin and tested with kage's node harness.
# A project of its own, built against an installed kage SDK (docs/api.md):
#
#   cmake -S examples/custom_node -B build/exposure -G Ninja -DCMAKE_PREFIX_PATH=<kage's prefix>
#   cmake --build build/exposure && ctest --test-dir build/exposure
#   KAGE_PLUGIN_PATH=build/exposure/libexposure.so kage nodes Exposure
#
# Inside kage's own tree (examples/CMakeLists.txt) the same file builds it against the tree.
cmake_minimum_required(VERSION 3.25)
project(kage_exposure VERSION 1.0 LANGUAGES CXX)

option(EXPOSURE_TESTS "build the node's test (needs GoogleTest)" ON)
if(NOT TARGET kage::kage)  # in kage's tree, the targets are there already
  find_package(kage 0.1 REQUIRED)
endif()

# The plugin: a module (loaded with dlopen, never linked) exporting only its registration function.
add_library(exposure MODULE exposure.cpp plugin.cpp)
target_link_libraries(exposure PRIVATE kage::kage)
set_target_properties(exposure PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

if(EXPOSURE_TESTS)
  enable_testing()
  find_package(GTest CONFIG REQUIRED)
  add_executable(exposure_test exposure.cpp exposure_test.cpp)
  target_link_libraries(exposure_test PRIVATE kage::testing GTest::gtest_main)
  target_compile_definitions(exposure_test PRIVATE EXPOSURE_PLUGIN="$<TARGET_FILE:exposure>")
  add_dependencies(exposure_test exposure)
  include(GoogleTest)
  gtest_discover_tests(exposure_test TEST_PREFIX "${EXPOSURE_TEST_PREFIX}" DISCOVERY_TIMEOUT 30)
endif()
