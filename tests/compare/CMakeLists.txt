pcm_test(compare_test SOURCES cloud_distances_test.cc mesh_distance_test.cc compact_bias_test.cc
         leaf_measures_test.cc refined_compare_test.cc compare_test.cc compare_summary_test.cc
         parallel_test.cc
         DEPS pcm_compare pcm_compare_summary pcm_simplify)
