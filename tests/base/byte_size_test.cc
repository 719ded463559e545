#include "core/base/byte_size.h"

#include <gtest/gtest.h>

namespace pcm {
namespace {

TEST(ByteSizeTest, ReadsBytesAndBinaryUnitsInEitherCase) {
  EXPECT_EQ(*ParseByteSize("65536"), 65536u);
  EXPECT_EQ(*ParseByteSize("64k"), 64u << 10);
  EXPECT_EQ(*ParseByteSize("512M"), 512u << 20);
  EXPECT_EQ(*ParseByteSize("1G"), uint64_t{1} << 30);
  EXPECT_EQ(*ParseByteSize("1GiB"), uint64_t{1} << 30);
  EXPECT_EQ(*ParseByteSize("2gb"), uint64_t{2} << 30);
  EXPECT_EQ(*ParseByteSize("3T"), uint64_t{3} << 40);
  EXPECT_EQ(*ParseByteSize("100B"), 100u);
}

TEST(ByteSizeTest, RefusesWhatIsNotASizeNamingItAndTheText) {
  for (const char* text :
       {"", "M", "-1G", "1.5G", "12Q", "1Gx", "99999999999999999999", "17179869184G"}) {
    const auto size = ParseByteSize(text, "--memory-limit");
    ASSERT_FALSE(size.ok()) << text;
    EXPECT_EQ(size.status().code(), StatusCode::kInvalidArgument) << text;
    EXPECT_NE(size.status().message().find("--memory-limit '" + std::string(text) + "'"),
              std::string::npos)
        << size.status().message();
  }
}

TEST(ByteSizeTest, FormatsWithTheLargestUnitThatReads) {
  EXPECT_EQ(FormatByteSize(100), "100 B");
  EXPECT_EQ(FormatByteSize(1536), "1.5 KiB");
  EXPECT_EQ(FormatByteSize(512u << 20), "512 MiB");
  EXPECT_EQ(FormatByteSize(uint64_t{1} << 30), "1 GiB");
}

}  // namespace
}  // namespace pcm
