pcm_test(octree_test SOURCES node_key_test.cc octree_test.cc adjacency_test.cc DEPS pcm_octree)
