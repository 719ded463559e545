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

# The codec benchmark: .pcmz against Draco (Debian: libdraco-dev), linked in process. Without
# Draco it is not built.
find_package(draco CONFIG QUIET)
if(draco_FOUND)
  add_executable(pcm_codec_bench codec_bench.cc codec_curves.cc codec_inputs.cc codec_speed.cc
                 draco_codec.cc pcm_cli.cc bd_rate.cc bench_support.cc sampled_input.cc)
  target_include_directories(pcm_codec_bench PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(pcm_codec_bench PRIVATE pcm_sampling pcm_io pcm_text draco::draco
                        nlohmann_json::nlohmann_json)
  target_compile_definitions(pcm_codec_bench PRIVATE PCM_BINARY="$<TARGET_FILE:pcm>"
                                                     PCM_TEST_DATA_DIR="${PCM_TEST_DATA_DIR}")
  add_dependencies(pcm_codec_bench pcm)
else()
  message(STATUS "Draco not found (libdraco-dev): pcm_codec_bench is not built")
endif()

# The quality benchmark: pcm's compact cloud against PCL's simplifiers (written here, as PCL
# computes them) and CGAL's (Debian: libcgal-dev, header only), in process, scored by
# core/compare. The peers and measures are a library for tests too. Without CGAL neither is built.
find_package(CGAL CONFIG QUIET)
if(CGAL_FOUND)
  include(CGAL_Eigen3_support)  # CGAL::Eigen3_support: Eigen diagonalises the covariances
  add_library(pcm_quality_peers STATIC simplify_peers.cc quality_measures.cc)
  target_include_directories(pcm_quality_peers PUBLIC ${PROJECT_SOURCE_DIR})
  # CGAL privately: its -frounding-math stays in this library.
  target_link_libraries(pcm_quality_peers PUBLIC pcm_compare PRIVATE CGAL::CGAL
                        CGAL::Eigen3_support)
  add_executable(pcm_quality_bench quality_bench.cc bench_support.cc)
  target_link_libraries(pcm_quality_bench PRIVATE pcm_quality_peers pcm_simplify pcm_sampling
                        pcm_test_support)
  pcm_test(quality_peers_test SOURCES simplify_peers_test.cc DEPS pcm_quality_peers TIMEOUT 60)
  pcm_test(pareto_position_test SOURCES pareto_position_test.cc
           DEPS pcm_quality_peers pcm_simplify pcm_tiles TIMEOUT 120)
else()
  message(STATUS
          "CGAL not found (libcgal-dev): pcm_quality_bench and pcm_quality_peers are not built")
endif()

# The benchmarks' pure parts, as a ctest test.
pcm_test(bench_test SOURCES bd_rate_test.cc bd_rate.cc)
