pcm_test(
    codec_test SOURCES block_codec_test.cc pcmz_stream_test.cc range_coder_test.cc DEPS pcm_codec)
