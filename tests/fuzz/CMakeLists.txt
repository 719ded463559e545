# Fuzz targets (README.md "Fuzzing"): the entry points are libraries, so that the regression test
# below replays through them, in every tree, the inputs that once crashed a target.
add_library(pcm_fuzz_files STATIC targets.cc)
target_include_directories(pcm_fuzz_files PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pcm_fuzz_files PUBLIC pcm_io pcm_pipeline)

add_library(pcm_fuzz_streams STATIC stream_targets.cc)
target_link_libraries(pcm_fuzz_streams PUBLIC pcm_fuzz_files pcm_job_streams pcm_compare_summary)

# The checked-in corpora and crashers, each through its target's entry point.
pcm_test(fuzz_regression_test SOURCES regression_test.cc DEPS pcm_fuzz_streams)
target_compile_definitions(fuzz_regression_test
                           PRIVATE PCM_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

if(PCM_FUZZ)
  # fuzz_<name> runs entry point <entry> under libFuzzer (tests/fuzz/run.sh).
  function(pcm_fuzz_target name entry library)
    add_executable(fuzz_${name} fuzz_target.cc)
    target_compile_definitions(fuzz_${name} PRIVATE PCM_FUZZ_ENTRY=${entry})
    target_link_libraries(fuzz_${name} PRIVATE ${library})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endfunction()
  pcm_fuzz_target(ply ReadPlyPoints pcm_fuzz_files)
  pcm_fuzz_target(xyz ReadXyzPoints pcm_fuzz_files)
  pcm_fuzz_target(off ReadOffPoints pcm_fuzz_files)
  pcm_fuzz_target(pcmz DecodePcmz pcm_fuzz_files)
  pcm_fuzz_target(mesh ReadMeshFile pcm_fuzz_files)
  pcm_fuzz_target(refine RefineCompactCloud pcm_fuzz_files)
  pcm_fuzz_target(job_stream RunJobStream pcm_fuzz_streams)
  pcm_fuzz_target(compare_stream RunCompareStream pcm_fuzz_streams)
endif()

# make_seeds.sh's writer of the stream targets' seeds; built only when asked for.
add_executable(pcm_fuzz_stream_seeds EXCLUDE_FROM_ALL make_stream_seeds.cc)
target_link_libraries(pcm_fuzz_stream_seeds PRIVATE pcm_wire pcm_io)
