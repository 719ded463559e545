// The binary PLY writer: round trips, header shape, determinism, atomicity, write errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>

#include <filesystem>
#include <string>
#include <utility>

#include "core/io/point_file.h"
#include "tests/io/io_test_util.h"
#include "tests/support/test_support.h"

namespace pcm::testing {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::StartsWith;

constexpr uint32_t kSeed = 99;

bool IsFifo(const std::string& path) {
  struct stat st;
  return ::lstat(path.c_str(), &st) == 0 && S_ISFIFO(st.st_mode);
}

// The final rename replaced whatever was at the output's path: a FIFO, a directory's name (as a
// link), a device such as /dev/null became a regular file. Now they are refused, naming the
// path, both before a job (CheckOutputFile) and when the writer opens and commits.
TEST(PlyWriterTest, RefusesOutputsThatAreNotRegularFiles) {
  ScratchDir dir;
  const PointBatch cloud = RandomCloud(10, kSeed, {});
  const std::string fifo = dir.File("fifo.ply");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  const std::string subdir = dir.File("sub.ply");
  std::filesystem::create_directory(subdir);
  const std::string to_dir = dir.File("to-dir.ply");
  std::filesystem::create_directory_symlink(subdir, to_dir);
  const std::string dangling = dir.File("dangling.ply");
  std::filesystem::create_symlink(dir.File("absent.ply"), dangling);
  for (const auto& [path, kind] : {std::pair{fifo, "a FIFO"},
                                   {subdir, "a directory"},
                                   {to_dir, "a symbolic link to a directory"},
                                   {dangling, "a symbolic link to nothing"}}) {
    for (const Status& status : {CheckOutputFile(path), WritePlyFile(path, cloud)}) {
      EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << path;
      EXPECT_THAT(status.message(), AllOf(StartsWith(path + ": "), HasSubstr(kind))) << path;
    }
  }
  EXPECT_TRUE(IsFifo(fifo));
  EXPECT_TRUE(std::filesystem::is_directory(subdir));
  EXPECT_TRUE(std::filesystem::is_symlink(to_dir));
  EXPECT_TRUE(CheckOutputFile("/dev/null").message().find("a character device") !=
              std::string::npos);
  EXPECT_TRUE(CheckOutputFile(dir.File("new.ply")).ok());

  // Something that appears at the path while the job runs is not replaced either.
  const std::string late = dir.File("late.ply");
  Result<std::unique_ptr<PointSink>> sink = OpenPlyWriter(late, PlyWriteOptions{});
  ASSERT_TRUE(sink.ok()) << sink.status().ToString();
  ASSERT_TRUE((*sink)->Write(cloud).ok());
  ASSERT_EQ(::mkfifo(late.c_str(), 0644), 0);
  Status commit = (*sink)->Commit();
  EXPECT_THAT(commit.message(), AllOf(HasSubstr(late), HasSubstr("a FIFO")));
  sink->reset();
  EXPECT_TRUE(IsFifo(late));
  EXPECT_EQ(dir.EntryCount(), 5u) << "no temporary file left";
}

// A symbolic link to a regular file is written through: the target gets the cloud, the link
// stays a link.
TEST(PlyWriterTest, WritesThroughALinkToARegularFile) {
  ScratchDir dir;
  const std::string target = dir.File("target.ply"), link = dir.File("link.ply");
  WriteFile(target, "old");
  std::filesystem::create_symlink(target, link);
  const PointBatch cloud = RandomCloud(10, kSeed, {});
  ASSERT_TRUE(CheckOutputFile(link).ok());
  Status status = WritePlyFile(link, cloud);
  ASSERT_TRUE(status.ok()) << status.ToString();
  EXPECT_TRUE(std::filesystem::is_symlink(link));
  Result<PointBatch> read = ReadPointFile(target);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  ExpectSameCloud(*read, cloud);
  EXPECT_EQ(dir.EntryCount(), 2u);
}

TEST(PlyWriterTest, RoundTripsEveryAttributeSet) {
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  for (bool normals : {false, true}) {
    for (bool features : {false, true}) {
      Attributes attributes{.normals = normals, .features = features};
      PointBatch cloud = RandomCloud(5000, kSeed, attributes);
      ScratchDir dir;
      std::string path = dir.File("out.ply");
      Status status = WritePlyFile(path, cloud, {"first comment", "second"});
      ASSERT_TRUE(status.ok()) << status.ToString();
      Result<std::unique_ptr<PointSource>> source = OpenPointFile(path);
      ASSERT_TRUE(source.ok()) << source.status().ToString();
      EXPECT_EQ((*source)->info().format, "ply binary_little_endian");
      EXPECT_EQ((*source)->info().point_count, 5000u);
      EXPECT_EQ((*source)->info().attributes, attributes);
      EXPECT_EQ((*source)->info().comments, (std::vector<std::string>{"first comment", "second"}));
      Result<PointBatch> read = ReadPointFile(path);
      ASSERT_TRUE(read.ok()) << read.status().ToString();
      ExpectSameCloud(*read, cloud);
    }
  }
}

TEST(PlyWriterTest, HeaderIsStandardPlyWithTheFinalCount) {
  PointBatch cloud = RandomCloud(1234, kSeed, Attributes{.normals = true, .features = true});
  ScratchDir dir;
  std::string path = dir.File("header.ply");
  ASSERT_TRUE(WritePlyFile(path, cloud, {"hello"}).ok());
  std::string bytes = ReadFileBytes(path);
  size_t end = bytes.find("end_header\n");
  ASSERT_NE(end, std::string::npos);
  std::string header = bytes.substr(0, end + 11);
  EXPECT_THAT(header, StartsWith("ply\nformat binary_little_endian 1.0\ncomment hello\n"
                                 "element vertex 1234\nproperty float x\nproperty float y\n"
                                 "property float z\nproperty float nx\nproperty float ny\n"
                                 "property float nz\nproperty uchar feature\ncomment "));
  EXPECT_EQ(bytes.size(), header.size() + 1234 * 25);
  // The padding keeps the header the same length whatever the count.
  ScratchDir other;
  ASSERT_TRUE(
      WritePlyFile(other.File("one.ply"), RandomCloud(1, kSeed, cloud.attributes()), {"hello"})
          .ok());
  EXPECT_EQ(ReadFileBytes(other.File("one.ply")).find("end_header\n"), end);
}

TEST(PlyWriterTest, BytesAreDeterministicAndIndependentOfChunking) {
  PointBatch cloud = RandomCloud(30'000, kSeed, Attributes{.normals = true});
  ScratchDir dir;
  ASSERT_TRUE(WritePlyFile(dir.File("a.ply"), cloud).ok());
  ASSERT_TRUE(WritePlyFile(dir.File("b.ply"), cloud).ok());
  PlyWriteOptions options;
  options.attributes = cloud.attributes();
  Result<std::unique_ptr<PointSink>> sink = OpenPlyWriter(dir.File("c.ply"), options);
  ASSERT_TRUE(sink.ok());
  for (size_t start = 0; start < cloud.size(); start += 7000) {
    PointBatch chunk(cloud.attributes());
    for (size_t i = start; i < std::min(cloud.size(), start + 7000); ++i)
      chunk.AppendFrom(cloud, i);
    ASSERT_TRUE((*sink)->Write(chunk).ok());
  }
  ASSERT_TRUE((*sink)->Commit().ok());
  std::string a = ReadFileBytes(dir.File("a.ply"));
  EXPECT_EQ(a, ReadFileBytes(dir.File("b.ply")));
  EXPECT_EQ(a, ReadFileBytes(dir.File("c.ply")));
}

TEST(PlyWriterTest, NothingIsLeftBehindWithoutCommit) {
  ScratchDir dir;
  {
    Result<std::unique_ptr<PointSink>> sink =
        OpenPlyWriter(dir.File("never.ply"), PlyWriteOptions{});
    ASSERT_TRUE(sink.ok());
    ASSERT_TRUE((*sink)->Write(RandomCloud(300'000, kSeed, Attributes{})).ok());
    EXPECT_EQ(dir.EntryCount(), 1u);  // the temporary file
  }
  EXPECT_EQ(dir.EntryCount(), 0u);

  Result<std::unique_ptr<PointSink>> sink = OpenPlyWriter(dir.File("done.ply"), PlyWriteOptions{});
  ASSERT_TRUE(sink.ok());
  ASSERT_TRUE((*sink)->Write(RandomCloud(10, kSeed, Attributes{})).ok());
  ASSERT_TRUE((*sink)->Commit().ok());
  EXPECT_EQ(dir.EntryCount(), 1u);  // only done.ply, no temporary
  EXPECT_TRUE(std::filesystem::exists(dir.File("done.ply")));
  sink->reset();
  EXPECT_TRUE(std::filesystem::exists(dir.File("done.ply")));
}

TEST(PlyWriterTest, CommitReplacesAnExistingFile) {
  ScratchDir dir;
  std::string path = dir.File("cloud.ply");
  WriteFile(path, "old contents");
  PointBatch cloud = RandomCloud(3, kSeed, Attributes{});
  ASSERT_TRUE(WritePlyFile(path, cloud).ok());
  Result<PointBatch> read = ReadPointFile(path);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  ExpectSameCloud(*read, cloud);
}

TEST(PlyWriterTest, MisuseIsReported) {
  ScratchDir dir;
  std::string path = dir.File("misuse.ply");
  PlyWriteOptions bad_comment;
  bad_comment.comments = {"two\nlines"};
  Result<std::unique_ptr<PointSink>> rejected = OpenPlyWriter(path, bad_comment);
  EXPECT_EQ(rejected.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(rejected.status().message(), AllOf(HasSubstr("misuse.ply"), HasSubstr("line break")));

  PlyWriteOptions with_normals;
  with_normals.attributes.normals = true;
  Result<std::unique_ptr<PointSink>> sink = OpenPlyWriter(path, with_normals);
  ASSERT_TRUE(sink.ok());
  Status status = (*sink)->Write(RandomCloud(2, kSeed, Attributes{}));
  EXPECT_EQ(status.code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(status.message(), AllOf(HasSubstr("misuse.ply"), HasSubstr("normals")));

  PointBatch nan_cloud = RandomCloud(3, kSeed, Attributes{.normals = true});
  nan_cloud.positions()[2].y() = std::numeric_limits<float>::quiet_NaN();
  status = (*sink)->Write(nan_cloud);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), AllOf(HasSubstr("point index 2"), HasSubstr("non-finite")));

  ASSERT_TRUE((*sink)->Commit().ok());
  EXPECT_EQ((*sink)->Write(RandomCloud(1, kSeed, Attributes{.normals = true})).code(),
            StatusCode::kFailedPrecondition);
  EXPECT_EQ((*sink)->Commit().code(), StatusCode::kFailedPrecondition);
}

TEST(PlyWriterTest, MissingDirectoryIsNotFound) {
  ScratchDir dir;
  Result<std::unique_ptr<PointSink>> sink =
      OpenPlyWriter(dir.File("no/such/dir/out.ply"), PlyWriteOptions{});
  EXPECT_EQ(sink.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(sink.status().message(), HasSubstr("out.ply"));
}

// A file-size limit makes write() fail with EFBIG, as a full disk fails with ENOSPC: both are
// RESOURCE_EXHAUSTED, name the path, and leave nothing behind.
TEST(PlyWriterTest, WriteFailureIsResourceExhaustedAndLeavesNothing) {
  ScratchDir dir;
  std::string path = dir.File("big.ply");
  struct rlimit old_limit;
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old_limit), 0);
  sighandler_t old_handler = signal(SIGXFSZ, SIG_IGN);
  struct rlimit limit = old_limit;
  limit.rlim_cur = 2 << 20;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &limit), 0);
  Status status = WritePlyFile(path, RandomCloud(400'000, kSeed, Attributes{}));
  setrlimit(RLIMIT_FSIZE, &old_limit);
  signal(SIGXFSZ, old_handler);
  EXPECT_EQ(status.code(), StatusCode::kResourceExhausted);
  EXPECT_THAT(status.message(), AllOf(HasSubstr("big.ply"), HasSubstr("cannot write")));
  EXPECT_EQ(dir.EntryCount(), 0u);
}

TEST(PlyWriterTest, BuildingRoundTripsThroughBinary) {
  Result<PointBatch> building = ReadPointFile(DataPath("building.ply"));
  ASSERT_TRUE(building.ok()) << building.status().ToString();
  ScratchDir dir;
  ASSERT_TRUE(WritePlyFile(dir.File("building.ply"), *building).ok());
  Result<PointBatch> again = ReadPointFile(dir.File("building.ply"));
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  ExpectSameCloud(*again, *building);
}

}  // namespace
}  // namespace pcm::testing
