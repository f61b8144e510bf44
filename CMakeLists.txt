cmake_minimum_required(VERSION 3.25)
project(kage VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(KAGE_BUILD_TESTS "Build the unit and end-to-end tests" ON)
option(KAGE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(KAGE_SANITIZE_THREAD "Build with ThreadSanitizer" OFF)
option(KAGE_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only; everything with ASan + UBSan)" OFF)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

if(KAGE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(KAGE_SANITIZE)
endif()
if(KAGE_SANITIZE_THREAD)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
  add_compile_definitions(KAGE_SANITIZE_THREAD)
endif()
if(KAGE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "KAGE_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++ (scripts/fuzz.sh does)")
  endif()
  # ASan + UBSan everywhere, and coverage for libFuzzer in every library; the fuzz targets link
  # libFuzzer's main (tests/fuzz/CMakeLists.txt).
  add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(KAGE_SANITIZE)
endif()

find_package(OpenImageIO CONFIG REQUIRED)
# Through pkg-config: on Debian 12 OpenImageIO's CMake config names an OpenCV include folder that
# only libopencv-dev would create, and OpenColorIO's lies outside CMake's search path.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OpenImageIO REQUIRED IMPORTED_TARGET OpenImageIO)
pkg_check_modules(OpenColorIO REQUIRED IMPORTED_TARGET OpenColorIO)
pkg_check_modules(OpenEXR REQUIRED IMPORTED_TARGET OpenEXR Imath)
find_package(OpenEXR CONFIG REQUIRED)
find_package(Imath CONFIG REQUIRED)
find_package(glm CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(TBB CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)

# Where the shipped group library (nodes/*.kage) is found at run time from the build tree.
set(KAGE_LIBRARY_DIR "${CMAKE_CURRENT_SOURCE_DIR}/nodes")

if(KAGE_BUILD_TESTS)
  enable_testing()
  find_package(GTest CONFIG REQUIRED)
endif()

add_subdirectory(core)
add_subdirectory(graph)
add_subdirectory(nodes)
add_subdirectory(apps)
add_subdirectory(examples)

find_package(benchmark CONFIG QUIET)
if(benchmark_FOUND)
  add_subdirectory(bench)
endif()

if(KAGE_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(KAGE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
