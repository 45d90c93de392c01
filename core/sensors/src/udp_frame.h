#pragma once
// The UDP payload inside a captured link-layer frame (Ethernet with VLAN tags, Linux cooked SLL/SLL2, BSD
// loopback, raw IPv4). Private to core/sensors: live capture, UDP replay and recover read frames alike.
#include <pcap/pcap.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>

namespace thermomap::udpframe {

inline std::uint16_t be16(const std::uint8_t* p) { return std::uint16_t((p[0] << 8) | p[1]); }

// nullptr for anything that is not an unfragmented IPv4/UDP datagram.
inline const std::uint8_t* udpPayload(int dlt, const std::uint8_t* d, std::size_t n, std::size_t& size, int& dst_port) {
  std::size_t off = 0;
  std::uint16_t proto = 0;
  if (dlt == DLT_EN10MB) {
    if (n < 14) return nullptr;
    proto = be16(d + 12);
    off = 14;
    while ((proto == 0x8100 || proto == 0x88A8) && off + 4 <= n) proto = be16(d + off + 2), off += 4;
  } else if (dlt == DLT_LINUX_SLL) {
    if (n < 16) return nullptr;
    proto = be16(d + 14), off = 16;
#ifdef DLT_LINUX_SLL2
  } else if (dlt == DLT_LINUX_SLL2) {
    if (n < 20) return nullptr;
    proto = be16(d), off = 20;
#endif
  } else if (dlt == DLT_NULL || dlt == DLT_LOOP) {
    proto = 0x0800, off = 4;
  } else {
    proto = (n > 0 && (d[0] >> 4) == 4) ? 0x0800 : 0;
  }
  if (proto != 0x0800 || off + 20 > n) return nullptr;
  const std::uint8_t* ip = d + off;
  const std::size_t ihl = std::size_t(ip[0] & 0x0F) * 4;
  if ((ip[0] >> 4) != 4 || ihl < 20 || ip[9] != 17 || off + ihl + 8 > n) return nullptr;
  if ((be16(ip + 6) & 0x3FFF) != 0) return nullptr;  // fragment
  const std::uint8_t* udp = ip + ihl;
  dst_port = be16(udp + 2);
  const std::size_t udp_len = be16(udp + 4);
  const std::size_t avail = n - off - ihl - 8;
  size = udp_len >= 8 ? std::min(udp_len - 8, avail) : avail;
  return udp + 8;
}

}  // namespace thermomap::udpframe
