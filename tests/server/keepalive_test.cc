// A client that vanishes without closing its connection (a pulled cable, a killed VM, a NAT
// that forgets the flow) used to hold its --max-jobs slot for ever. The server's keepalive pings
// find such a peer: here a proxy between client and server stops passing bytes, both ways,
// without closing anything, and the job's slot must come free.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <utility>

#include <gtest/gtest.h>

#include "tests/server/server_fixture.h"

namespace pcm::testing {
namespace {

// Closes a descriptor on scope exit.
class Fd {
 public:
  explicit Fd(int fd = -1) : fd_(fd) {}
  Fd(Fd&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
  Fd& operator=(Fd&& other) noexcept {
    std::swap(fd_, other.fd_);
    return *this;
  }
  ~Fd() {
    if (fd_ >= 0) close(fd_);
  }
  int get() const { return fd_; }

 private:
  int fd_;
};

// Forwards one TCP connection from a loopback port to `target_port` until Freeze(), then holds
// both connections open and passes nothing more.
class FreezingProxy {
 public:
  explicit FreezingProxy(int target_port) : target_port_(target_port) {
    listener_ = Fd(socket(AF_INET, SOCK_STREAM, 0));
    sockaddr_in address = Loopback(0);
    bind(listener_.get(), reinterpret_cast<sockaddr*>(&address), sizeof(address));
    listen(listener_.get(), 1);
    socklen_t length = sizeof(address);
    getsockname(listener_.get(), reinterpret_cast<sockaddr*>(&address), &length);
    port_ = ntohs(address.sin_port);
    thread_ = std::thread([this] { Run(); });
  }
  ~FreezingProxy() {
    stop_ = true;
    thread_.join();
  }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  void Freeze() { frozen_ = true; }

 private:
  static sockaddr_in Loopback(int port) {
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(static_cast<uint16_t>(port));
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    return address;
  }

  void Run() {
    pollfd accepting{listener_.get(), POLLIN, 0};
    while (!stop_ && poll(&accepting, 1, 50) == 0) {
    }
    if (stop_) return;
    Fd client(accept(listener_.get(), nullptr, nullptr));
    Fd server(socket(AF_INET, SOCK_STREAM, 0));
    sockaddr_in target = Loopback(target_port_);
    if (connect(server.get(), reinterpret_cast<sockaddr*>(&target), sizeof(target)) != 0) return;
    char buffer[65536];
    while (!stop_) {
      if (frozen_) {  // hold both ends open, pass nothing
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        continue;
      }
      pollfd ends[2] = {{client.get(), POLLIN, 0}, {server.get(), POLLIN, 0}};
      if (poll(ends, 2, 50) <= 0) continue;
      for (int side = 0; side < 2; ++side) {
        if (!(ends[side].revents & (POLLIN | POLLHUP))) continue;
        const ssize_t got = read(ends[side].fd, buffer, sizeof(buffer));
        if (got <= 0) return;
        if (write(ends[1 - side].fd, buffer, static_cast<size_t>(got)) != got) return;
      }
    }
  }

  const int target_port_;
  Fd listener_;
  int port_ = 0;
  std::atomic<bool> stop_{false}, frozen_{false};
  std::thread thread_;
};

int PortOf(const std::string& address) { return std::stoi(address.substr(address.rfind(':') + 1)); }

TEST(KeepaliveTest, AClientThatVanishesWithoutClosingFreesItsSlot) {
  server::ServiceConfig config;
  config.max_jobs = 1;
  config.idle_timeout_seconds = 0;  // only the pings can find the vanished client
  config.keepalive_seconds = 1;
  TestServer server(config);
  FreezingProxy proxy(PortOf(server.address()));

  auto channel = grpc::CreateChannel(proxy.address(), grpc::InsecureChannelCredentials());
  auto stub = v1::PointCloudService::NewStub(channel);
  grpc::ClientContext vanishing;
  auto stream = stub->Simplify(&vanishing);
  ASSERT_TRUE(stream->Write(HeaderRequest(4'000)));
  ASSERT_TRUE(server.WaitForWorkDirEntries(1, 5.0));  // the job holds the one slot
  proxy.Freeze();
  // Pinged after 1 s, dropped 1 s later: the job ends and its work dir goes.
  EXPECT_TRUE(server.WaitForWorkDirEntries(0, 10.0));
  ExpectGoodSimplify(server);  // the one slot is free again
  vanishing.TryCancel();
  EXPECT_FALSE(stream->Finish().ok());
}

}  // namespace
}  // namespace pcm::testing
