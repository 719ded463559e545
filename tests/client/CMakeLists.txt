pcm_test(cli_test SOURCES cli_test.cc DEPS pcm_io nlohmann_json::nlohmann_json)
target_compile_definitions(cli_test PRIVATE PCM_BINARY="$<TARGET_FILE:pcm>")
add_dependencies(cli_test pcm)
pcm_test(render_options_test SOURCES render_options_test.cc DEPS pcm_render_options)
pcm_test(engine_flags_test SOURCES engine_flags_test.cc DEPS pcm_io pcm_pipeline
         nlohmann_json::nlohmann_json
         TIMEOUT 300)
target_compile_definitions(engine_flags_test PRIVATE PCM_BINARY="$<TARGET_FILE:pcm>")
add_dependencies(engine_flags_test pcm)
