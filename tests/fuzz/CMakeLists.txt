# libFuzzer targets (KAGE_FUZZ=ON, clang only; everything is then built with AddressSanitizer and
# UndefinedBehaviorSanitizer). scripts/fuzz.sh builds them in build/fuzz and runs each for a
# bounded time from its seed corpus in corpus/<target>/.
set(KAGE_FUZZ_TARGETS graph graph_shape groups set frames keys read_image)
foreach(name ${KAGE_FUZZ_TARGETS})
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE kage_testing)
  target_compile_definitions(fuzz_${name} PRIVATE KAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_compile_options(fuzz_${name} PRIVATE -Wall -Wextra)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()
