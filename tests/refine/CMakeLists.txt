pcm_test(refine_test SOURCES loop_rules_test.cc fan_test.cc refine_test.cc round_trip_test.cc
         tiled_refine_test.cc DEPS
             pcm_refine pcm_simplify pcm_compare)
