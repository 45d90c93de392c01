#pragma once
// Helpers shared by the session / rosbag tests: temporary folders and UDP payloads from a real pcap.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "thermomap/io/types.h"

namespace thermomap::testutil {

// The message of the InputError that f throws, or "<no InputError>".
template <typename F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "<no InputError>";
}

inline std::string sharedData(const std::string& rel) { return std::string(THERMOMAP_SHARED_DATA) + "/" + rel; }

// A fresh empty folder under the build tree, removed at destruction.
struct TempDir {
  std::filesystem::path path;
  explicit TempDir(const std::string& tag) {
    std::random_device rd;
    path = std::filesystem::path(THERMOMAP_BINARY_DIR) / "test-tmp" / (tag + "-" + std::to_string(rd()));
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  std::string operator/(const std::string& rel) const { return (path / rel).string(); }
};

struct UdpPacket {
  std::int64_t stamp_ns = 0;
  int dst_port = 0;
  std::vector<std::uint8_t> payload;
};

// Classic little-endian microsecond pcap with Ethernet framing (as the MRPT recordings are).
inline std::vector<UdpPacket> readUdpPackets(const std::string& path, std::size_t limit = SIZE_MAX) {
  std::ifstream f(path, std::ios::binary);
  std::vector<std::uint8_t> buf((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  std::vector<UdpPacket> out;
  if (buf.size() < 24) return out;
  auto u32 = [&](std::size_t o) {
    return std::uint32_t(buf[o]) | std::uint32_t(buf[o + 1]) << 8 | std::uint32_t(buf[o + 2]) << 16 |
           std::uint32_t(buf[o + 3]) << 24;
  };
  if (u32(0) != 0xA1B2C3D4u || u32(20) != 1) return out;
  std::size_t pos = 24;
  while (pos + 16 <= buf.size() && out.size() < limit) {
    const std::uint32_t sec = u32(pos), usec = u32(pos + 4), incl = u32(pos + 8);
    const std::size_t d = pos + 16;
    pos = d + incl;
    if (pos > buf.size()) break;
    if (incl < 42 || buf[d + 12] != 0x08 || buf[d + 13] != 0x00 || buf[d + 23] != 17) continue;
    const std::size_t ihl = std::size_t(buf[d + 14] & 15) * 4;
    const std::size_t udp = d + 14 + ihl;
    if (udp + 8 > pos) continue;
    UdpPacket p;
    p.stamp_ns = std::int64_t(sec) * 1000000000LL + std::int64_t(usec) * 1000;
    p.dst_port = buf[udp + 2] << 8 | buf[udp + 3];
    const std::size_t udp_len = std::size_t(buf[udp + 4] << 8 | buf[udp + 5]);
    if (udp_len < 8) continue;
    const std::size_t end = std::min(pos, udp + udp_len);  // drop Ethernet padding
    p.payload.assign(buf.begin() + std::ptrdiff_t(udp + 8), buf.begin() + std::ptrdiff_t(end));
    out.push_back(std::move(p));
  }
  return out;
}

inline std::string readText(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}
inline void writeText(const std::string& path, const std::string& s) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f << s;
}

}  // namespace thermomap::testutil
