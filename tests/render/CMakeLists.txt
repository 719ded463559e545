pcm_test(render_test
         SOURCES camera_test.cc font_test.cc png_test.cc render_test.cc shading_test.cc
                 splat_test.cc png_read.cc
         DEPS pcm_render PNG::PNG TIMEOUT 120)
