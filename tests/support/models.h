// Dense clouds sampled from the bundled meshes, and the meshes' sharp edges, for tests.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "core/io/mesh_file.h"
#include "core/sampling/surface_sampler.h"

namespace pcm::testing {

struct SampledModel {
  TriangleMesh mesh;
  SurfaceSamples samples;  // points with face normals, and each point's face
};

// Samples tests/data/<name> (e.g. "bunny.off") at `count` points; aborts the test on failure.
SampledModel SampleModel(const std::string& name, size_t count, uint64_t seed = 7);

struct Segment {
  Vec3f a, b;
};

// Mesh edges shared by two faces whose normals differ by more than `degrees`.
std::vector<Segment> SharpEdges(const TriangleMesh& mesh, double degrees);

// Points every `spacing` along the segments (at least the two ends of each).
std::vector<Vec3f> SampleSegments(const std::vector<Segment>& segments, float spacing);

}  // namespace pcm::testing
