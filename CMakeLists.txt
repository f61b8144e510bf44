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

# Installed layout (GNUInstallDirs: bin/, lib/, include/kage/, share/kage/); the binaries find
# the library, and the library its shadow group files, relative to where they are installed.
include(GNUInstallDirs)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

add_subdirectory(core)
add_subdirectory(graph)
add_subdirectory(nodes)

# The engine (core, graph and the built-in nodes) is one shared library, libkage.so, that kage,
# kage-view, the tests and every plugin link: a plugin's node types must register into the very
# Registry::global() the host reads, so the engine's code and state must be in the process once.
# core/, graph/ and nodes/ stay separate object libraries with their own settings.
foreach(part kage_core kage_graph kage_nodes)
  # Position-independent for the shared library; no semantic interposition, so that calls within
  # the library are still inlined and bound directly as they were in the static libraries.
  set_target_properties(${part} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_compile_options(${part} PRIVATE -fno-semantic-interposition)
endforeach()
add_library(kage_engine SHARED)
set_target_properties(kage_engine PROPERTIES OUTPUT_NAME kage EXPORT_NAME kage
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
target_link_libraries(kage_engine
  PRIVATE $<BUILD_INTERFACE:kage_core> $<BUILD_INTERFACE:kage_graph> $<BUILD_INTERFACE:kage_nodes>
          PkgConfig::OpenImageIO PkgConfig::OpenColorIO nlohmann_json::nlohmann_json TBB::tbbmalloc ${CMAKE_DL_LIBS}
  # core/parallel.h, a public header, is oneTBB's parallel_for underneath.
  PUBLIC TBB::tbb
  # In the tree, kage's own apps and tests also include the nodes' private headers (glm).
  INTERFACE $<BUILD_INTERFACE:glm::glm>)
# The public headers are C++20: a project that links kage compiles as C++20 at least.
target_compile_features(kage_engine PUBLIC cxx_std_20)
target_include_directories(kage_engine PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  # Users write <kage/graph/node_type.h>; the public headers include one another as "core/...".
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/kage>)
include(cmake/sdk.cmake)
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

include(cmake/install.cmake)
