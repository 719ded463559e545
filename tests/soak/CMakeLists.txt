# The soak run: one `pcm serve`, many concurrent clients for N minutes (see the README's
# Service section). Built with the rest so that it keeps compiling; not a ctest test.
add_executable(pcm_soak soak_main.cc soak_clients.cc good_jobs.cc hostile_calls.cc serve_child.cc
               server_monitor.cc soak_report.cc soak_tally.cc)
target_link_libraries(pcm_soak PRIVATE pcm_remote pcm_client_core pcm_compare_summary
                      pcm_sampling pcm_test_support)
target_compile_definitions(pcm_soak PRIVATE PCM_NET_BINARY="$<TARGET_FILE:pcm-net>")
add_dependencies(pcm_soak pcm-net)
