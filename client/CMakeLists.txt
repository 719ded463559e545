add_library(pcm_client_lib STATIC commands.cc progress_bar.cc summary.cc)
target_include_directories(pcm_client_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pcm_client_lib PUBLIC pcm_pipeline pcm_sampling pcm_io CLI11::CLI11
                      nlohmann_json::nlohmann_json spdlog::spdlog)

add_executable(pcm main.cc)
target_link_libraries(pcm PRIVATE pcm_client_lib)
