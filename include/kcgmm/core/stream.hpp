// Pose records streamed out as they are made, for a live consumer (a game
// engine, a VR scene, Blender): `kcgmm track|pipeline --stream udp://HOST:PORT`.
//
// udp://HOST:PORT: every record is one UDP datagram holding exactly the JSON
// line poses.jsonl gets for that frame (poses.hpp), without the newline; HOST
// is a name, an IPv4 address or a bracketed IPv6 address ([::1]). Fire and
// forget: no connection, no retransmission, nothing waits for a receiver (none
// listening is no error; the kernel's "port unreachable" replies are counted
// as refused). A datagram carries at most 65507 bytes (IPv4; the 8-byte UDP
// and 20-byte IP headers of 65535): a longer record is not sent but counted as
// too_big (a body record is about 7.7 KB, a hand's about 9.5 KB; on a network, as
// opposed to this host, anything over the ~1472 bytes of one Ethernet frame
// travels as IP fragments and is lost whole when one fragment is).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace kcgmm {

class PoseStream {
 public:
  static constexpr std::size_t kMaxDatagram = 65507;
  // Throws OptionError for a URL that is not udp://HOST:PORT (saying why) and
  // InputError(url, ...) for a host that does not resolve or a socket that
  // cannot be made.
  explicit PoseStream(const std::string& url);
  ~PoseStream();
  PoseStream(const PoseStream&) = delete;
  PoseStream& operator=(const PoseStream&) = delete;

  // One datagram; never blocks. False when it was not sent (too big, or the
  // send failed: refused or the socket's buffer full).
  bool send(std::string_view record);

  const std::string& url() const { return url_; }
  std::size_t sent() const { return sent_; }
  std::size_t too_big() const { return too_big_; }
  std::size_t refused() const { return refused_; }  // every other failed send

 private:
  std::string url_;
  int socket_ = -1;
  std::size_t sent_ = 0, too_big_ = 0, refused_ = 0;
};

}  // namespace kcgmm
