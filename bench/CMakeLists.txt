# Benchmarks (Google Benchmark). Speed claims in the README come from these, never from tests.
add_executable(kage_bench interactive_bench.cpp memory_bench.cpp blur_bench.cpp)
target_link_libraries(kage_bench PRIVATE kage_engine kage_viewmodel benchmark::benchmark PkgConfig::OpenImageIO)
target_compile_definitions(kage_bench PRIVATE KAGE_MAKE_CHARACTER="$<TARGET_FILE:make_character>" KAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_options(kage_bench PRIVATE -Wall -Wextra)
add_dependencies(kage_bench make_character)

# The io-floor of bench/batch.sh: the batch job's decoding and encoding without the graph.
add_executable(kage_iofloor io_floor.cpp)
target_link_libraries(kage_iofloor PRIVATE kage_engine)
target_compile_options(kage_iofloor PRIVATE -Wall -Wextra)

# The C++ side of bench/python_overhead.py.
add_executable(kage_edit_loop edit_loop.cpp)
target_link_libraries(kage_edit_loop PRIVATE kage_engine)
target_compile_options(kage_edit_loop PRIVATE -Wall -Wextra)
