# server/: the gRPC service, a thin adapter from streams to core jobs.
# pcm_wire: proto <-> core conversions, shared with the remote client.
add_library(pcm_wire STATIC pcmz_wire.cc wire.cc)
target_include_directories(pcm_wire PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pcm_wire PUBLIC pcm_proto pcm_pipeline fmt::fmt)

# pcm_job_streams: a job's upload and download halves as its job reads and writes them, without
# gRPC's server (the fuzz targets drive them from bytes).
add_library(pcm_job_streams STATIC compare_upload.cc job_output.cc mesh_upload.cc pcmz_upload.cc
                                   stream_source.cc)
target_include_directories(pcm_job_streams PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pcm_job_streams PUBLIC pcm_wire pcm_pipeline pcm_compare fmt::fmt)

add_library(pcm_server STATIC compare_reactor.cc job_reactor.cc job_slots.cc job_support.cc
                              server.cc service.cc service_config.cc work_dir.cc)
target_include_directories(pcm_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pcm_server PUBLIC pcm_job_streams pcm_wire pcm_pipeline pcm_compare
                                        pcm_compare_summary
                                        ${PCM_GRPC_REFLECTION_LIBRARIES} ${PCM_GRPC_LIBRARIES}
                                        spdlog::spdlog Threads::Threads)
