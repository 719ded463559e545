// ReadMesh: OFF and PLY meshes in every encoding, fan triangulation, index validation.
#include "core/io/mesh_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "tests/io/io_test_util.h"
#include "tests/support/test_support.h"

namespace pcm::testing {
namespace {

using ::testing::AllOf;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

using Tri = std::array<uint32_t, 3>;

// A unit square as one quad and a triangle on top, in a PLY of `format`. The face element
// carries an extra scalar before the indices, and an extra element follows.
std::string SquarePly(const std::string& format, const std::string& index_type, bool faces_first) {
  RecordEncoder vertices(format);
  for (auto [x, y] : {std::pair{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0, 2}}) {
    vertices.Scalar("double", x);
    vertices.Scalar("double", y);
    vertices.Scalar("double", 0);
    vertices.EndRecord();
  }
  RecordEncoder faces(format);
  faces.Scalar("uchar", 9);
  faces.List("uchar", index_type, {0, 1, 2, 3});
  faces.EndRecord();
  faces.Scalar("uchar", 9);
  faces.List("uchar", index_type, {3, 2, 4});
  faces.EndRecord();
  RecordEncoder extra(format);
  extra.List("int", "float", {1.5, 2.5});
  extra.EndRecord();
  std::string vertex_header =
      "element vertex 5\nproperty double x\nproperty double y\nproperty double z\n";
  std::string face_header =
      "element face 2\nproperty uchar flags\nproperty list uchar " + index_type + " vertex_index\n";
  std::string header = "ply\nformat " + format + " 1.0\n" +
                       (faces_first ? face_header + vertex_header : vertex_header + face_header) +
                       "element extra 1\nproperty list int float values\nend_header\n";
  return header + (faces_first ? faces.body() + vertices.body() : vertices.body() + faces.body()) +
         extra.body();
}

TEST(MeshFileTest, PlyMeshesInEveryEncodingAndOrder) {
  for (std::string format : {"ascii", "binary_little_endian", "binary_big_endian"}) {
    for (std::string index_type : {"int", "uint", "ushort", "uchar"}) {
      for (bool faces_first : {false, true}) {
        SCOPED_TRACE(format + " " + index_type + (faces_first ? " faces first" : ""));
        ScratchDir dir;
        std::string path = dir.File("square.ply");
        WriteFile(path, SquarePly(format, index_type, faces_first));
        Result<TriangleMesh> mesh = ReadMesh(path);
        ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
        ASSERT_EQ(mesh->vertices.size(), 5u);
        EXPECT_EQ(mesh->vertices[4], Vec3f(0, 2, 0));
        EXPECT_THAT(mesh->faces, ElementsAre(Tri{0, 1, 2}, Tri{0, 2, 3}, Tri{3, 2, 4}));
      }
    }
  }
}

TEST(MeshFileTest, OffPolygonsAreFanTriangulated) {
  ScratchDir dir;
  std::string path = dir.File("shape.off");
  WriteFile(path,
            "OFF\n# pentagon and triangle\n6 2 0\n0 0 0\n1 0 0\n2 1 0\n1 2 0\n0 1 0\n"
            "5 5 5\n5 0 1 2 3 4\n3 0 4 5 255 0 0\n");
  Result<TriangleMesh> mesh = ReadMesh(path);
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  EXPECT_EQ(mesh->vertices.size(), 6u);
  EXPECT_THAT(mesh->faces, ElementsAre(Tri{0, 1, 2}, Tri{0, 2, 3}, Tri{0, 3, 4}, Tri{0, 4, 5}));
}

TEST(MeshFileTest, BundledModels) {
  Result<TriangleMesh> bunny = ReadMesh(DataPath("bunny.off"));
  ASSERT_TRUE(bunny.ok()) << bunny.status().ToString();
  EXPECT_EQ(bunny->vertices.size(), 37'706u);
  EXPECT_EQ(bunny->faces.size(), 75'408u);
  Result<TriangleMesh> fandisk = ReadMesh(DataPath("fandisk.off"));
  ASSERT_TRUE(fandisk.ok()) << fandisk.status().ToString();
  EXPECT_EQ(fandisk->vertices.size(), 6'475u);
  EXPECT_EQ(fandisk->faces.size(), 12'946u);
  EXPECT_THAT(fandisk->faces.front(), ElementsAre(0u, 1u, 2u));
}

class MeshErrorTest : public ::testing::Test {
 protected:
  Status ErrorFor(const std::string& name, const std::string& contents) {
    WriteFile(dir_.File(name), contents);
    Result<TriangleMesh> mesh = ReadMesh(dir_.File(name));
    return mesh.ok() ? Status::Ok() : mesh.status();
  }
  ScratchDir dir_;
};

TEST_F(MeshErrorTest, Off) {
  EXPECT_EQ(ErrorFor("absent.off", "").code(), StatusCode::kInvalidArgument);
  Result<TriangleMesh> missing = ReadMesh(dir_.File("nothing.off"));
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);

  Status status = ErrorFor("magic.off", "COFF\n3 1 0\n");
  EXPECT_THAT(status.message(), AllOf(HasSubstr("magic.off:1:"), HasSubstr("bad magic")));

  const std::string kVertices = "0 0 0\n1 0 0\n0 1 0\n";
  status = ErrorFor("range.off", "OFF\n3 1 0\n" + kVertices + "3 0 1 3\n");
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(),
              AllOf(HasSubstr("range.off:6:"), HasSubstr("face 0"),
                    HasSubstr("vertex index 3 out of range"), HasSubstr("0 to 2")));

  status = ErrorFor("negative.off", "OFF\n3 1 0\n" + kVertices + "3 0 -1 2\n");
  EXPECT_THAT(status.message(), AllOf(HasSubstr("negative.off:6:"), HasSubstr("vertex index -1")));

  status = ErrorFor("two.off", "OFF\n3 1 0\n" + kVertices + "2 0 1\n");
  EXPECT_THAT(status.message(), AllOf(HasSubstr("two.off:6:"), HasSubstr("at least 3")));

  status = ErrorFor("noface.off", "OFF\n3 0 0\n" + kVertices);
  EXPECT_THAT(status.message(), AllOf(HasSubstr("noface.off:2:"), HasSubstr("no faces")));

  status = ErrorFor("cut.off", "OFF\n3 2 0\n" + kVertices + "3 0 1 2\n");
  EXPECT_THAT(status.message(), AllOf(HasSubstr("cut.off:6:"), HasSubstr("truncated"),
                                      HasSubstr("1 of 2 declared faces")));

  status = ErrorFor("short.off", "OFF\n3 1 0\n" + kVertices + "3 0 1\n");
  EXPECT_THAT(status.message(), AllOf(HasSubstr("short.off:6:"), HasSubstr("too few values")));

  status = ErrorFor("trail.off", "OFF\n3 1 0\n" + kVertices + "3 0 1 2\n3 0 1 2\n");
  EXPECT_THAT(status.message(), AllOf(HasSubstr("trail.off:7:"), HasSubstr("trailing data")));
}

// Counts the file's size cannot hold are refused before anything is read or allocated.
TEST_F(MeshErrorTest, DeclaredCountsBeyondTheFileAreRefused) {
  RecordEncoder vertices("binary_little_endian");
  for (int i = 0; i < 9; ++i) vertices.Scalar("float", i);
  const std::string ply =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\n"
      "property float x\nproperty float y\nproperty float z\n"
      "element face 1000000000000\nproperty list uchar int vertex_indices\nend_header\n" +
      vertices.body();
  Status status = ErrorFor("faces.ply", ply);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(),
              AllOf(HasSubstr("faces.ply: byte " + std::to_string(ply.size()) + ": truncated"),
                    HasSubstr("1000000000000 declared 'face' records"),
                    HasSubstr("records of at least 1 byte"), HasSubstr("'face' on header line 7")));
  status = ErrorFor("faces.off", "OFF\n3 1000000000000 0\n0 0 0\n1 0 0\n0 1 0\n");
  EXPECT_THAT(status.message(),
              AllOf(HasSubstr("faces.off:2: truncated"),
                    HasSubstr("3 vertices and 1000000000000 faces"), HasSubstr("byte 40")));
}

TEST_F(MeshErrorTest, Ply) {
  std::string header =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\n"
      "property float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  RecordEncoder body("binary_little_endian");
  for (int i = 0; i < 9; ++i) body.Scalar("float", i);
  body.List("uchar", "int", {0, 1, 7});
  Status status = ErrorFor("range.ply", header + body.body());
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(),
              AllOf(HasSubstr("range.ply: byte " + std::to_string(header.size() + 36 + 1 + 8)),
                    HasSubstr("face 0"), HasSubstr("vertex index 7 out of range")));

  status = ErrorFor("cut.ply", header + body.body().substr(0, 36 + 1 + 4));
  EXPECT_THAT(status.message(), AllOf(HasSubstr("cut.ply: byte"), HasSubstr("truncated"),
                                      HasSubstr("0 of 1 declared faces")));

  std::string ascii =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n3 0 1 -2\n";
  status = ErrorFor("ascii.ply", ascii);
  EXPECT_THAT(status.message(), AllOf(HasSubstr("ascii.ply:13:"), HasSubstr("vertex index -2")));

  status = ErrorFor("nofaces.ply",
                    "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                    "property float y\nproperty float z\nend_header\n1 2 3\n");
  EXPECT_THAT(status.message(), AllOf(HasSubstr("nofaces.ply:7:"), HasSubstr("no faces")));

  status = ErrorFor("floatidx.ply",
                    "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                    "property float y\nproperty float z\nelement face 1\n"
                    "property list uchar float vertex_indices\nend_header\n");
  EXPECT_THAT(status.message(),
              AllOf(HasSubstr("floatidx.ply:7:"), HasSubstr("must be a list of integers")));
}

}  // namespace
}  // namespace pcm::testing
