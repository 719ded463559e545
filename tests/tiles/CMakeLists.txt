pcm_test(tiles_test SOURCES outlier_fence_test.cc tile_files_test.cc tile_flow_test.cc
         tile_plan_test.cc tile_set_test.cc
         DEPS pcm_tiles TIMEOUT 120)
