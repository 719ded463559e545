pcm_test(features_test SOURCES pca_test.cc plane_fit_test.cc classify_test.cc DEPS pcm_features)
