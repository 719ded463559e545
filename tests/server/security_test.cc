// TLS and the bearer token, accepted and refused. The certificates are made for the test with
// the openssl command line.
#include <cstdlib>

#include <gtest/gtest.h>

#include "client/remote.h"
#include "core/io/point_file.h"
#include "tests/server/server_fixture.h"
#include "tests/support/models.h"

namespace pcm::testing {
namespace {

// A self-signed certificate for 127.0.0.1 and localhost: <dir>/<name>.pem and <name>-key.pem.
bool MakeCertificate(const ScratchDir& dir, const std::string& name) {
  const std::string command =
      "openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=localhost"
      " -addext subjectAltName=IP:127.0.0.1,DNS:localhost -keyout " +
      dir.File(name + "-key.pem") + " -out " + dir.File(name + ".pem") + " >/dev/null 2>&1";
  return std::system(command.c_str()) == 0;
}

class SecurityTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SampledModel model = SampleModel("bunny.off", 20'000, 5);
    input_ = dir_.File("bunny.ply");
    ASSERT_TRUE(WritePlyFile(input_, model.samples.points).ok());
  }

  Status Simplify(const client::RemoteOptions& remote) {
    auto result = SimplifyRemotely(remote, input_, dir_.File("out.ply"), {.rate = 0.1});
    return result.ok() ? Status::Ok() : result.status();
  }

  ScratchDir dir_;
  std::string input_;
};

TEST_F(SecurityTest, TlsClientWithTheRightCaIsServedOthersAreNot) {
  ASSERT_TRUE(MakeCertificate(dir_, "server")) << "openssl req failed";
  ASSERT_TRUE(MakeCertificate(dir_, "other"));
  server::ServiceConfig config;
  config.tls_cert_file = dir_.File("server.pem");
  config.tls_key_file = dir_.File("server-key.pem");
  TestServer server(config);

  client::RemoteOptions tls = server.Remote();
  tls.tls_ca_file = dir_.File("server.pem");
  auto health = client::CheckHealth(tls, "");
  ASSERT_TRUE(health.ok()) << health.status().ToString();
  EXPECT_EQ(*health, "SERVING");
  const Status served = Simplify(tls);
  EXPECT_TRUE(served.ok()) << served.ToString();

  client::RemoteOptions plain = server.Remote();
  plain.timeout_seconds = 2;
  EXPECT_EQ(Simplify(plain).code(), StatusCode::kUnavailable);

  client::RemoteOptions wrong_ca = server.Remote();
  wrong_ca.tls_ca_file = dir_.File("other.pem");
  wrong_ca.timeout_seconds = 2;
  EXPECT_EQ(Simplify(wrong_ca).code(), StatusCode::kUnavailable);
  EXPECT_EQ(server.WorkDirEntries(), 0u);
}

TEST_F(SecurityTest, BearerTokenIsRequiredOnJobsButNotOnHealth) {
  WriteFile(dir_.File("token"), "s3cret-token\n");
  server::ServiceConfig config;
  config.auth_token_file = dir_.File("token");
  TestServer server(config);

  client::RemoteOptions right = server.Remote();
  right.auth_token = "s3cret-token";
  const Status served = Simplify(right);
  EXPECT_TRUE(served.ok()) << served.ToString();

  // Refused before any message is read: no job, no work dir.
  for (const char* metadata :
       {"", "Bearer wrong-token", "Bearer s3cret-token-and-more", "s3cret-token"}) {
    SCOPED_TRACE(metadata);
    std::vector<std::pair<std::string, std::string>> headers;
    if (*metadata != '\0') headers.push_back({"authorization", metadata});
    const grpc::Status status =
        SendRaw(server.address(), {HeaderRequest(3), EndRequest()}, nullptr, headers);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAUTHENTICATED) << status.error_message();
    EXPECT_NE(status.error_message().find("token"), std::string::npos);
  }
  const Status refused = Simplify(server.Remote());
  EXPECT_NE(refused.message().find("UNAUTHENTICATED"), std::string::npos) << refused.ToString();
  EXPECT_EQ(server.WorkDirEntries(), 0u);

  auto health = client::CheckHealth(server.Remote(), "");  // probes send no token
  ASSERT_TRUE(health.ok()) << health.status().ToString();
  EXPECT_EQ(*health, "SERVING");
}

}  // namespace
}  // namespace pcm::testing
