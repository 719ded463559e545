pcm_test(pipeline_test SOURCES outlier_job_test.cc simplify_job_test.cc tile_keeper_test.cc
         tiled_job_test.cc tiled_refine_job_test.cc
         DEPS pcm_pipeline)
