add_subdirectory(kage)
add_subdirectory(kage-view)
# The Python module needs the interpreter it is loaded into to be built as kage is: not under the
# sanitizers (their runtime would have to be preloaded into python3), which test the engine itself.
option(KAGE_PYTHON "Build the Python module (apps/python)" ON)
if(KAGE_PYTHON AND NOT KAGE_SANITIZE AND NOT KAGE_SANITIZE_THREAD AND NOT KAGE_FUZZ)
  add_subdirectory(python)
endif()
