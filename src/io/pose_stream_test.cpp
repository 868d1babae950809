// PoseStream: a record arrives whole as one datagram at a local receiver, in
// order; bad URLs are refused saying why; an oversized record is counted, not
// sent; no receiver is no error.
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/stream.hpp>

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <string>

namespace kcgmm {
namespace {

// A UDP socket on 127.0.0.1 at a free port, with a receive timeout.
struct Receiver {
  int fd = -1;
  int port = 0;
  Receiver() {
    fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = 0;
    EXPECT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    socklen_t n = sizeof a;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
    port = ntohs(a.sin_port);
    timeval timeout{5, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  }
  ~Receiver() { ::close(fd); }
  std::string receive() const {
    std::string buffer(1 << 17, '\0');
    const ssize_t n = ::recv(fd, buffer.data(), buffer.size(), 0);
    return n < 0 ? std::string("<nothing>") : buffer.substr(0, static_cast<std::size_t>(n));
  }
};

TEST(PoseStream, EachRecordArrivesWholeAsOneDatagramInOrder) {
  Receiver receiver;
  PoseStream stream("udp://127.0.0.1:" + std::to_string(receiver.port));
  const std::string big(20000, 'x');  // larger than a body record, smaller than a datagram
  EXPECT_TRUE(stream.send(R"({"frame":0})"));
  EXPECT_TRUE(stream.send(R"({"frame":1,"pad":")" + big + "\"}"));
  EXPECT_EQ(receiver.receive(), R"({"frame":0})");
  EXPECT_EQ(receiver.receive(), R"({"frame":1,"pad":")" + big + "\"}");
  EXPECT_EQ(stream.sent(), 2u);
  // By name too.
  PoseStream by_name("udp://localhost:" + std::to_string(receiver.port));
  EXPECT_EQ(by_name.url(), "udp://localhost:" + std::to_string(receiver.port));
}

TEST(PoseStream, ARecordOverTheDatagramLimitIsCountedNotSent) {
  Receiver receiver;
  PoseStream stream("udp://127.0.0.1:" + std::to_string(receiver.port));
  EXPECT_FALSE(stream.send(std::string(PoseStream::kMaxDatagram + 1, 'x')));
  EXPECT_EQ(stream.too_big(), 1u);
  EXPECT_EQ(stream.sent(), 0u);
  EXPECT_TRUE(stream.send(std::string(PoseStream::kMaxDatagram, 'y')));  // the limit itself goes
  EXPECT_EQ(receiver.receive().size(), PoseStream::kMaxDatagram);
}

TEST(PoseStream, NoReceiverIsNoError) {
  int port = 0;
  {
    Receiver gone;  // a port that was free a moment ago
    port = gone.port;
  }
  PoseStream stream("udp://127.0.0.1:" + std::to_string(port));
  for (int k = 0; k < 3; ++k) stream.send("{}");  // the kernel's refusals are counted
  EXPECT_EQ(stream.sent() + stream.refused(), 3u);
}

TEST(PoseStream, BadUrlsAreRefusedSayingWhy) {
  const std::pair<const char*, const char*> cases[] = {
      {"tcp://127.0.0.1:9763", "unsupported scheme 'tcp'"},
      {"127.0.0.1:9763", "no scheme"},
      {"udp://127.0.0.1", "no :PORT"},
      {"udp://:9763", "no host"},
      {"udp://127.0.0.1:0", "port '0'"},
      {"udp://127.0.0.1:70000", "port '70000'"},
      {"udp://127.0.0.1:97x", "port '97x'"},
      {"udp://::1:9763", "brackets"},
      {"udp://[::1:9763", "unclosed"},
      {"udp://127.0.0.1:9763/poses", "a path"},
  };
  for (const auto& [url, why] : cases) {
    try {
      PoseStream stream(url);
      ADD_FAILURE() << url << " accepted";
    } catch (const OptionError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(url), std::string::npos) << what;
      EXPECT_NE(what.find(why), std::string::npos) << what;
      EXPECT_NE(what.find("udp://HOST:PORT"), std::string::npos) << what;
    }
  }
}

}  // namespace
}  // namespace kcgmm
