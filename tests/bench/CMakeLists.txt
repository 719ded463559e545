# Benchmarks: not ctest tests; run with tests/bench/run.sh (see the README).
add_executable(pcm_bench simplify_bench.cc bench_support.cc sampled_input.cc scale_series.cc)
target_include_directories(pcm_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(pcm_bench PRIVATE pcm_sampling pcm_io nlohmann_json::nlohmann_json)
target_compile_definitions(pcm_bench PRIVATE PCM_BINARY="$<TARGET_FILE:pcm>"
                                             PCM_TEST_DATA_DIR="${PCM_TEST_DATA_DIR}")
add_dependencies(pcm_bench pcm)

add_executable(pcm_refine_bench refine_bench.cc bench_support.cc)
target_include_directories(pcm_refine_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(pcm_refine_bench PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(pcm_refine_bench PRIVATE PCM_BINARY="$<TARGET_FILE:pcm>"
                                                    PCM_TEST_DATA_DIR="${PCM_TEST_DATA_DIR}")
add_dependencies(pcm_refine_bench pcm)
