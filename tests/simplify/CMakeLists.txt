pcm_test(simplify_test SOURCES budget_test.cc simplify_test.cc classify_leaves_test.cc
         edge_quality_test.cc farthest_spread_test.cc orientation_test.cc tile_budget_test.cc
         tiled_simplify_test.cc surface_points_test.cc leaf_selection_test.cc
         DEPS pcm_simplify pcm_tiles pcm_compare)
