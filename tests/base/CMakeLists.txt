pcm_test(base_test SOURCES status_test.cc point_batch_test.cc byte_size_test.cc temp_output_test.cc
         DEPS pcm_geometry pcm_io)
