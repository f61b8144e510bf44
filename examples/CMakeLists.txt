add_executable(make_character make_character.cpp)
target_link_libraries(make_character PRIVATE PkgConfig::OpenImageIO)
target_compile_options(make_character PRIVATE -Wall -Wextra)

# The stairs plate and its depth for examples/stairs.kage.
add_executable(make_stairs make_stairs.cpp)
target_link_libraries(make_stairs PRIVATE PkgConfig::OpenImageIO)
target_compile_options(make_stairs PRIVATE -Wall -Wextra)

# A user's own node type, tested with the public node-testing helper.
if(KAGE_BUILD_TESTS)
  add_executable(example_exposure_test custom_node/exposure.cpp custom_node/exposure_test.cpp)
  target_link_libraries(example_exposure_test PRIVATE kage_testing GTest::gtest_main)
  include(GoogleTest)
  gtest_discover_tests(example_exposure_test TEST_PREFIX "examples." DISCOVERY_TIMEOUT 30)
endif()
