pcm_test(sampling_test SOURCES surface_sampler_test.cc DEPS pcm_sampling)
