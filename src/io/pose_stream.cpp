// PoseStream (stream.hpp): records as UDP datagrams on a connected socket.
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/stream.hpp>

#include <cerrno>
#include <charconv>
#include <cstring>

#include <netdb.h>
#include <sys/socket.h>
#include <unistd.h>

namespace kcgmm {

namespace {

struct Endpoint {
  std::string host, port;
};

Endpoint parse_url(const std::string& url) {
  const std::string scheme = "udp://";
  auto bad = [&](const std::string& why) {
    return OptionError("--stream '" + url + "': " + why + " (expected udp://HOST:PORT, e.g. udp://127.0.0.1:9763)");
  };
  if (url.rfind(scheme, 0) != 0) {
    const std::size_t colon = url.find("://");
    throw bad(colon == std::string::npos ? "no scheme"
                                         : "unsupported scheme '" + url.substr(0, colon) + "' (only udp)");
  }
  const std::string rest = url.substr(scheme.size());
  Endpoint e;
  std::string port;
  if (!rest.empty() && rest.front() == '[') {  // [IPv6]:port
    const std::size_t close = rest.find(']');
    if (close == std::string::npos) throw bad("unclosed '[' in the host");
    e.host = rest.substr(1, close - 1);
    if (close + 1 >= rest.size() || rest[close + 1] != ':') throw bad("no :PORT after the host");
    port = rest.substr(close + 2);
  } else {
    const std::size_t colon = rest.rfind(':');
    if (colon == std::string::npos) throw bad("no :PORT");
    e.host = rest.substr(0, colon);
    port = rest.substr(colon + 1);
    if (e.host.find(':') != std::string::npos) throw bad("an IPv6 host must be in brackets, [::1]");
  }
  if (e.host.empty()) throw bad("no host");
  if (port.find('/') != std::string::npos) throw bad("a path after the port");
  int value = 0;
  const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
  if (port.empty() || ec != std::errc() || end != port.data() + port.size() || value < 1 || value > 65535)
    throw bad("port '" + port + "' is not a number from 1 to 65535");
  e.port = std::to_string(value);
  return e;
}

}  // namespace

PoseStream::PoseStream(const std::string& url) : url_(url) {
  const Endpoint e = parse_url(url);
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_DGRAM;
  hints.ai_protocol = IPPROTO_UDP;
  addrinfo* found = nullptr;
  if (const int rc = ::getaddrinfo(e.host.c_str(), e.port.c_str(), &hints, &found); rc != 0)
    throw InputError(url, "cannot resolve host '" + e.host + "': " + ::gai_strerror(rc));
  std::string why = "no address";
  for (addrinfo* a = found; a; a = a->ai_next) {
    const int s = ::socket(a->ai_family, a->ai_socktype, a->ai_protocol);
    if (s < 0) {
      why = std::strerror(errno);
      continue;
    }
    // connect() on UDP only fixes the destination (send() instead of sendto()).
    if (::connect(s, a->ai_addr, a->ai_addrlen) == 0) {
      socket_ = s;
      break;
    }
    why = std::strerror(errno);
    ::close(s);
  }
  ::freeaddrinfo(found);
  if (socket_ < 0) throw InputError(url, "cannot open a UDP socket to " + e.host + ":" + e.port + ": " + why);
}

PoseStream::~PoseStream() {
  if (socket_ >= 0) ::close(socket_);
}

bool PoseStream::send(std::string_view record) {
  if (record.size() > kMaxDatagram) {
    ++too_big_;
    return false;
  }
  const ssize_t n = ::send(socket_, record.data(), record.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
  if (n == static_cast<ssize_t>(record.size())) {
    ++sent_;
    return true;
  }
  if (n < 0 && errno == EMSGSIZE) ++too_big_;
  else ++refused_;
  return false;
}

}  // namespace kcgmm
