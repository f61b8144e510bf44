# The Python module (`import kage`): pybind11 over libkage.so, the engine the CLI and the viewer
# link. Built into <build>/python, so `PYTHONPATH=<build>/python python3 -c "import kage"` works from
# the build folder; installed under <prefix>/lib/python3/dist-packages.
# Debian's interpreter, where scripts/setup.sh puts NumPy and pytest, before any other python3 on
# PATH (pyenv's, say, which has neither).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

pybind11_add_module(kage_python MODULE kage_module.cpp)
set_target_properties(kage_python PROPERTIES OUTPUT_NAME kage
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python
  # From <prefix>/lib/python3/dist-packages, libkage.so is two folders up.
  INSTALL_RPATH "$ORIGIN/../..")
target_link_libraries(kage_python PRIVATE kage_render kage_testing TBB::tbb)
target_compile_definitions(kage_python PRIVATE KAGE_VERSION="${PROJECT_VERSION}")
target_compile_options(kage_python PRIVATE -Wall -Wextra)

install(TARGETS kage_python LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages)
# The interpreter the tests (tests/CMakeLists.txt) run the module in.
set(KAGE_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} CACHE INTERNAL "")
