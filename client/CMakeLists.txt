# `pcm render`'s flag parsing, on its own so tests can link it without the commands.
add_library(pcm_render_options STATIC render_options.cc)
target_include_directories(pcm_render_options PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pcm_render_options PUBLIC pcm_render pcm_text)

# The remote client: streams a cloud to a pcm server (tests link it without the commands).
add_library(pcm_remote STATIC remote.cc remote_output.cc remote_upload.cc)
target_include_directories(pcm_remote PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pcm_remote PUBLIC pcm_wire pcm_server)

# What both executables share, compiled once (codec_commands.cc is the same in both).
add_library(pcm_client_core STATIC codec_commands.cc engine_flags.cc flag_checks.cc output_flags.cc
            progress_bar.cc refine_summary.cc space_check.cc stop_signals.cc summary.cc)
target_include_directories(pcm_client_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pcm_client_core PUBLIC pcm_pipeline pcm_sampling pcm_io pcm_compare_summary
                      pcm_text pcm_render_options CLI11::CLI11 nlohmann_json::nlohmann_json
                      spdlog::spdlog)

# pcm: the embedded CLI, without gRPC (its memory and start-up are the core's). It hands serve,
# health and --server over to pcm-net (launcher.h).
add_executable(pcm main.cc commands.cc cloud_commands.cc launcher.cc)
target_link_libraries(pcm PRIVATE pcm_client_core)

# pcm-net: the same commands with the server and the remote client.
add_executable(pcm-net main.cc commands.cc cloud_commands.cc remote_commands.cc)
target_compile_definitions(pcm-net PRIVATE PCM_NETWORK=1)
target_link_libraries(pcm-net PRIVATE pcm_client_core pcm_remote pcm_server)
add_dependencies(pcm pcm-net)
