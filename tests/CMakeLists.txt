# One executable per test file, so a test file builds (and fails) on its own. Files are found by
# pattern: adding tests/<area>/<name>_test.cpp adds a test.
include(GoogleTest)

# These run as one CTest test each, all their cases in one process: the catalogue of bad inputs
# shares its set-up and runs its kage processes a few at a time.
set(KAGE_ONE_PROCESS_TESTS apps_errors_test)

# Plugins for the plugin loader's tests and the catalogue: each is bad in one way (tests/plugins/).
set(KAGE_TEST_PLUGINS no_register future_api throws duplicate_builtin exposure_again)
foreach(plugin ${KAGE_TEST_PLUGINS})
  add_library(kage_test_${plugin} MODULE plugins/${plugin}.cpp)
  target_link_libraries(kage_test_${plugin} PRIVATE kage_engine)
  set_target_properties(kage_test_${plugin} PROPERTIES OUTPUT_NAME ${plugin} PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/plugins)
  list(APPEND KAGE_TEST_PLUGIN_TARGETS kage_test_${plugin})
endforeach()

# The farm tests' Slurm cluster: every file of it in this folder (scripts/slurm-cluster.sh).
set(KAGE_SLURM_DIR ${CMAKE_CURRENT_BINARY_DIR}/slurm)
# A cluster an earlier run left (a ctest killed before its cleanup) is stopped first. A
# MaxArraySize of 41 (Slurm's default is 1001) lets a test see submit keep within it.
add_test(NAME farm.ClusterStart COMMAND sh -c "'${PROJECT_SOURCE_DIR}/scripts/slurm-cluster.sh' stop '${KAGE_SLURM_DIR}' 2> /dev/null; rm -rf '${KAGE_SLURM_DIR}' && exec '${PROJECT_SOURCE_DIR}/scripts/slurm-cluster.sh' start '${KAGE_SLURM_DIR}' MaxArraySize=41")
add_test(NAME farm.ClusterStop COMMAND ${PROJECT_SOURCE_DIR}/scripts/slurm-cluster.sh stop ${KAGE_SLURM_DIR})
set_tests_properties(farm.ClusterStart PROPERTIES FIXTURES_SETUP slurm LABELS farm RESOURCE_LOCK slurm TIMEOUT 60)
set_tests_properties(farm.ClusterStop PROPERTIES FIXTURES_CLEANUP slurm LABELS farm RESOURCE_LOCK slurm TIMEOUT 60)

file(GLOB_RECURSE KAGE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(source ${KAGE_TEST_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  get_filename_component(dir ${source} DIRECTORY)
  get_filename_component(area ${dir} NAME)
  set(target ${area}_${name})
  add_executable(${target} ${source})
  target_link_libraries(${target} PRIVATE kage_testing kage_render GTest::gtest_main GTest::gmock PkgConfig::OpenImageIO glm::glm
    nlohmann_json::nlohmann_json)
  target_compile_definitions(${target} PRIVATE
    KAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    KAGE_BINARY="$<TARGET_FILE:kage>"
    KAGE_MAKE_CHARACTER="$<TARGET_FILE:make_character>"
    KAGE_TEST_PLUGINS="${CMAKE_CURRENT_BINARY_DIR}/plugins"
    KAGE_EXPOSURE_PLUGIN="$<TARGET_FILE:exposure>")
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  add_dependencies(${target} kage make_character exposure ${KAGE_TEST_PLUGIN_TARGETS})
  # The viewer's tests: its view-model, and the app itself for the tests that run it under Xvfb.
  if(area STREQUAL "view")
    target_link_libraries(${target} PRIVATE kage_viewmodel)
    target_compile_definitions(${target} PRIVATE KAGE_VIEW_BINARY="$<TARGET_FILE:kage-view>")
    add_dependencies(${target} kage-view)
  endif()
  if(area STREQUAL "sdk")
    # The SDK from outside: installs this build into a temporary prefix and builds the example
    # plugin against it, some minutes of work. Labelled, so that the sanitizer presets leave it out
    # (it tests the installation, not memory); the optimised run is the one that counts.
    target_compile_definitions(${target} PRIVATE KAGE_BUILD_DIR="${CMAKE_BINARY_DIR}" KAGE_VIEW_BINARY="$<TARGET_FILE:kage-view>"
      KAGE_PYTHON="${KAGE_PYTHON_EXECUTABLE}")
    add_dependencies(${target} kage-view kage_testing)
    if(TARGET kage_python)
      add_dependencies(${target} kage_python)
    endif()
    add_test(NAME ${area}.${name} COMMAND ${target})
    set_tests_properties(${area}.${name} PROPERTIES LABELS sdk RESOURCE_LOCK xvfb TIMEOUT 1200
      ENVIRONMENT "KAGE_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp")
  elseif(area STREQUAL "farm")
    # kage farm against a real one-node Slurm cluster, started by the fixture below and stopped
    # after the last farm test whatever its outcome. Labelled "farm": the sanitizer presets leave
    # them out (they test the scheduling, not memory, and take a minute or two); one at a time,
    # on the cluster's two CPUs.
    target_compile_definitions(${target} PRIVATE KAGE_SLURM_CONF="${KAGE_SLURM_DIR}/slurm.conf")
    gtest_discover_tests(${target} TEST_PREFIX "${area}." DISCOVERY_TIMEOUT 30
      PROPERTIES LABELS farm FIXTURES_REQUIRED slurm RESOURCE_LOCK slurm TIMEOUT 600
      ENVIRONMENT "KAGE_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp")
  elseif(target IN_LIST KAGE_ONE_PROCESS_TESTS)
    add_test(NAME ${area}.${name} COMMAND ${target})
    set_tests_properties(${area}.${name} PROPERTIES ENVIRONMENT "KAGE_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp" TIMEOUT 600)
  elseif(target STREQUAL "view_gui_test")
    # Each case starts its own Xvfb with `xvfb-run -a`, whose choice of a free display races
    # with another starting at the same moment: one at a time.
    gtest_discover_tests(${target} TEST_PREFIX "${area}." DISCOVERY_TIMEOUT 30
      PROPERTIES ENVIRONMENT "KAGE_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp" RESOURCE_LOCK xvfb TIMEOUT 600)
  else()
    gtest_discover_tests(${target} TEST_PREFIX "${area}." DISCOVERY_TIMEOUT 30
      PROPERTIES ENVIRONMENT "KAGE_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp")
  endif()
endforeach()

# ThreadSanitizer build only: proof that the run can fail. A deliberate race in a parallelFor body
# must be reported (tests/tsan/race_canary.cpp).
if(KAGE_SANITIZE_THREAD)
  add_executable(tsan_race_canary tsan/race_canary.cpp)
  target_link_libraries(tsan_race_canary PRIVATE kage_engine)
  add_test(NAME core.ThreadSanitizerReportsARaceInAParallelForBody COMMAND tsan_race_canary)
  set_tests_properties(core.ThreadSanitizerReportsARaceInAParallelForBody PROPERTIES
    PASS_REGULAR_EXPRESSION "WARNING: ThreadSanitizer: data race")
endif()

# The Python module's tests (tests/python/test_*.py), with Debian's pytest on the real module from
# this build: a CTest test per file, so they run side by side. Not in the sanitizer builds, which
# do not build the module (apps/CMakeLists.txt).
if(TARGET kage_python)
  add_executable(kage_test_resave python/resave.cpp)
  target_link_libraries(kage_test_resave PRIVATE kage_engine)
  file(GLOB KAGE_PYTHON_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
  foreach(test ${KAGE_PYTHON_TESTS})
    get_filename_component(name ${test} NAME_WE)
    add_test(NAME python.${name}
      COMMAND ${KAGE_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test})
    set_tests_properties(python.${name} PROPERTIES LABELS python TIMEOUT 600 ENVIRONMENT
      "PYTHONPATH=${CMAKE_BINARY_DIR}/python;KAGE_SOURCE_DIR=${PROJECT_SOURCE_DIR};KAGE_BINARY=$<TARGET_FILE:kage>;KAGE_RESAVE=$<TARGET_FILE:kage_test_resave>;KAGE_MAKE_CHARACTER=$<TARGET_FILE:make_character>;KAGE_EXPOSURE_PLUGIN=$<TARGET_FILE:exposure>;KAGE_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp;PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()
