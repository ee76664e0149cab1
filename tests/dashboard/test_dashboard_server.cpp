// The dashboard server's limits: bounded history (meta kept), a Host check against DNS
// rebinding, a bounded number of event streams with the page still served, and a warning when
// bound beyond loopback.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "masa/dashboard/dashboard_server.hpp"

using masa::dashboard::DashboardServer;
using masa::dashboard::EventHub;
using nlohmann::json;

namespace {

// A raw client that asks for /events and keeps the connection open; returns its status line.
struct StreamClient {
  int fd = -1;
  std::string status;
  explicit StreamClient(int port) {
    fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) return;
    const std::string req = "GET /events HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) + "\r\n\r\n";
    if (::send(fd, req.data(), req.size(), 0) < 0) return;
    char buf[512];
    const ssize_t n = ::recv(fd, buf, sizeof buf - 1, 0);  // the status line arrives first
    if (n > 0) status = std::string(buf, static_cast<size_t>(n)).substr(0, 12);
  }
  ~StreamClient() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

TEST(EventHub, KeepsABoundedHistoryAndTheMeta) {
  EventHub hub(100);
  hub.push({{"type", "meta"}, {"set", "S"}});
  for (int i = 0; i < 1000; ++i) hub.push({{"type", "theta"}, {"t", i}});
  EXPECT_EQ(hub.size(), 1001u);
  EXPECT_EQ(hub.held(), 100u);
  size_t next = 0;
  const auto got = hub.wait_from(next, std::chrono::milliseconds(0));
  ASSERT_EQ(got.size(), 101u);  // the meta, then the last 100
  EXPECT_EQ(json::parse(got[0])["type"], "meta");
  EXPECT_EQ(json::parse(got[1])["t"], 900);
  EXPECT_EQ(json::parse(got.back())["t"], 999);
  EXPECT_EQ(next, 1001u);
  // A client that fell behind skips what was dropped.
  size_t late = 5;
  for (int i = 1000; i < 1200; ++i) hub.push({{"type", "theta"}, {"t", i}});
  const auto rest = hub.wait_from(late, std::chrono::milliseconds(0));
  ASSERT_EQ(rest.size(), 100u);
  EXPECT_EQ(json::parse(rest[0])["t"], 1100);
}

TEST(DashboardServer, AnswersOnlyItsOwnHostName) {
  EXPECT_TRUE(masa::dashboard::dashboard_host_allowed("127.0.0.1:8765", "127.0.0.1", 8765));
  EXPECT_TRUE(masa::dashboard::dashboard_host_allowed("localhost:8765", "127.0.0.1", 8765));
  EXPECT_TRUE(masa::dashboard::dashboard_host_allowed("[::1]:8765", "127.0.0.1", 8765));
  EXPECT_TRUE(masa::dashboard::dashboard_host_allowed("LOCALHOST", "127.0.0.1", 8765));
  EXPECT_FALSE(masa::dashboard::dashboard_host_allowed("evil.example:8765", "127.0.0.1", 8765));
  EXPECT_FALSE(masa::dashboard::dashboard_host_allowed("127.0.0.1:9999", "127.0.0.1", 8765));
  EXPECT_FALSE(masa::dashboard::dashboard_host_allowed("", "127.0.0.1", 8765));
  EXPECT_TRUE(masa::dashboard::dashboard_host_allowed("10.1.2.3:80", "10.1.2.3", 80));

  EventHub hub;
  DashboardServer server(hub, "127.0.0.1", 0);
  server.start();
  httplib::Client c("127.0.0.1", server.port());
  const auto ok = c.Get("/healthz");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200);
  // A rebinding page's request carries its own name in Host.
  const auto bad = c.Get("/", {{"Host", "attacker.example:" + std::to_string(server.port())}});
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 403);
  EXPECT_EQ(bad->body.find("<html"), std::string::npos);
  server.stop();
}

TEST(DashboardServer, BoundedStreamsLeaveThePageReachable) {
  EventHub hub;
  hub.push({{"type", "meta"}, {"set", "S"}});
  DashboardServer server(hub, "127.0.0.1", 0);
  server.start();
  std::vector<std::unique_ptr<StreamClient>> clients;
  for (int i = 0; i < DashboardServer::kMaxStreams; ++i) {
    clients.push_back(std::make_unique<StreamClient>(server.port()));
    EXPECT_EQ(clients.back()->status, "HTTP/1.1 200") << i;
  }
  StreamClient extra(server.port());
  EXPECT_EQ(extra.status, "HTTP/1.1 503");
  httplib::Client c("127.0.0.1", server.port());
  c.set_read_timeout(5, 0);
  const auto page = c.Get("/");
  ASSERT_TRUE(page) << "the page timed out with every stream taken";
  EXPECT_EQ(page->status, 200);
  // A stream closed frees its slot once the server's next keep-alive write finds it gone (every
  // 0.5 s): polled until then, with a deadline.
  clients.pop_back();
  bool reopened = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!reopened && std::chrono::steady_clock::now() < deadline) {
    StreamClient again(server.port());
    reopened = again.status == "HTTP/1.1 200";
    if (!reopened) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_TRUE(reopened);
  server.stop();
}
