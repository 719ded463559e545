# The compare report's formatting, on its own so tests can link it without the commands.
add_library(pcm_compare_summary STATIC compare_summary.cc)
target_include_directories(pcm_compare_summary PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pcm_compare_summary PUBLIC pcm_compare nlohmann_json::nlohmann_json
                      spdlog::spdlog)

# `pcm render`'s flag parsing, on its own so tests can link it without the commands.
add_library(pcm_render_options STATIC render_options.cc)
target_include_directories(pcm_render_options PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pcm_render_options PUBLIC pcm_render)

# The remote client: streams a cloud to a pcm server (tests link it without the commands).
add_library(pcm_remote STATIC remote.cc)
target_include_directories(pcm_remote PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pcm_remote PUBLIC pcm_wire pcm_server)

add_library(pcm_client_lib STATIC cloud_commands.cc commands.cc progress_bar.cc refine_summary.cc
            remote_commands.cc summary.cc)
target_include_directories(pcm_client_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pcm_client_lib PUBLIC pcm_pipeline pcm_sampling pcm_io pcm_compare_summary
                      pcm_render_options pcm_remote pcm_server CLI11::CLI11 nlohmann_json::nlohmann_json
                      spdlog::spdlog)

add_executable(pcm main.cc)
target_link_libraries(pcm PRIVATE pcm_client_lib)
