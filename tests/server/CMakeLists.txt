# The gRPC service over loopback: a real server on 127.0.0.1 port 0, and `pcm serve` as a child.
pcm_test(server_test
         SOURCES server_fixture.cc server_test.cc malformed_stream_test.cc security_test.cc
                 serve_process_test.cc pcmz_wire_test.cc wire_test.cc keepalive_test.cc
         DEPS pcm_server pcm_remote TIMEOUT 300)
target_compile_definitions(server_test PRIVATE PCM_BINARY="$<TARGET_FILE:pcm>")
add_dependencies(server_test pcm)

# The container and deployment files parse (YAML) and carry what the README promises.
add_test(NAME deploy_manifests_test
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_manifests.py ${PROJECT_SOURCE_DIR})
set_tests_properties(deploy_manifests_test PROPERTIES TIMEOUT 60)

# The Compare RPC: remote and local reports, malformed streams, the token, work dirs.
pcm_test(compare_rpc_test SOURCES server_fixture.cc compare_rpc_test.cc
         DEPS pcm_server pcm_remote pcm_compare_summary TIMEOUT 120)
target_compile_definitions(compare_rpc_test PRIVATE PCM_BINARY="$<TARGET_FILE:pcm>")
add_dependencies(compare_rpc_test pcm)
