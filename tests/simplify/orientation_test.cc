#include "core/simplify/orientation.h"

#include <vector>

#include <gtest/gtest.h>

#include "core/base/random.h"

namespace pcm {
namespace {

// Many links between few parts, as a tile's blocks give them: each pair linked several times,
// in several buckets and relations.
std::vector<PartLink> ManyLinks(uint32_t parts, size_t links, uint64_t seed) {
  Rng rng(seed);
  std::vector<PartLink> out;
  for (size_t i = 0; i < links; ++i) {
    const auto a = static_cast<uint32_t>(rng.NextU64() % parts);
    const auto b = static_cast<uint32_t>((a + 1 + rng.NextU64() % 3) % parts);  // near a
    out.push_back({a, b, static_cast<int8_t>(rng.NextU64() % 8),
                   static_cast<int8_t>(rng.NextU64() % 2 ? 1 : -1)});
  }
  return out;
}

TEST(StrongestLinksTest, KeepTheFirstLinkOfTheHighestBucketPerPair) {
  const std::vector<PartLink> links = {{0, 1, 2, 1}, {1, 0, 5, -1}, {2, 1, 3, 1},
                                       {0, 1, 5, 1}, {1, 2, 3, -1}, {3, 0, -1, 1}};
  const std::vector<PartLink> kept = StrongestLinks(links);
  ASSERT_EQ(kept.size(), 3u);  // (1,0) bucket 5, (2,1) bucket 3, the unscored one
  EXPECT_EQ(kept[0].a, 1u);
  EXPECT_EQ(kept[0].relation, -1);
  EXPECT_EQ(kept[1].a, 2u);
  EXPECT_EQ(kept[1].relation, 1);
  EXPECT_EQ(kept[2].bucket, -1);
}

TEST(StrongestLinksTest, GiveTheFlipsOfAllLinks) {
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    const uint32_t parts = 200;
    std::vector<float> top_z(parts);
    Rng rng(seed * 977);
    for (float& z : top_z) z = static_cast<float>(rng.NextU64() % 1000);
    const std::vector<PartLink> links = ManyLinks(parts, 3000, seed);
    const std::vector<PartLink> kept = StrongestLinks(links);
    EXPECT_LT(kept.size(), links.size() / 2);
    EXPECT_EQ(OrientParts(top_z, kept), OrientParts(top_z, links)) << "seed " << seed;
  }
}

}  // namespace
}  // namespace pcm
