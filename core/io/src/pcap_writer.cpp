// Plain classic-pcap writing (no libpcap needed): global header, then per packet a record header and an
// Ethernet II / IPv4 / UDP frame around the payload.
#include "thermomap/io/pcap_writer.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <vector>

#include "thermomap/io/types.h"

namespace thermomap {

namespace {

void put16le(std::vector<std::uint8_t>& b, std::uint16_t v) {
  b.push_back(std::uint8_t(v));
  b.push_back(std::uint8_t(v >> 8));
}
void put32le(std::vector<std::uint8_t>& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(std::uint8_t(v >> (8 * i)));
}
void put16be(std::vector<std::uint8_t>& b, std::uint16_t v) {
  b.push_back(std::uint8_t(v >> 8));
  b.push_back(std::uint8_t(v));
}

constexpr std::size_t kEthernetBytes = 14, kIpv4Bytes = 20, kUdpBytes = 8;
constexpr std::size_t kMaxUdpPayload = 65535 - kIpv4Bytes - kUdpBytes;

}  // namespace

PcapWriter::PcapWriter(const std::string& path, int snaplen) : path_(path), snaplen_(snaplen > 0 ? snaplen : 65535) {
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) throw InputError(path + ": cannot create pcap file: " + std::strerror(errno));
  std::vector<std::uint8_t> h;
  put32le(h, 0xA1B2C3D4u);  // microsecond timestamps
  put16le(h, 2);
  put16le(h, 4);
  put32le(h, 0);  // thiszone
  put32le(h, 0);  // sigfigs
  put32le(h, std::uint32_t(snaplen_));
  put32le(h, 1);  // LINKTYPE_ETHERNET
  if (std::fwrite(h.data(), 1, h.size(), file_) != h.size()) {
    std::fclose(file_);
    file_ = nullptr;
    throw InputError(path + ": cannot write the pcap header");
  }
}

PcapWriter::~PcapWriter() {
  if (file_) std::fclose(file_);
}

void PcapWriter::flush() {
  if (file_ && std::fflush(file_) != 0) throw InputError(path_ + ": write failed: " + std::strerror(errno));
}

void PcapWriter::close() {
  if (!file_) return;
  const bool ok = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!ok) throw InputError(path_ + ": error closing pcap file: " + std::strerror(errno));
}

void PcapWriter::writeUdp(const std::uint8_t* payload, std::size_t n, std::int64_t stamp_ns, int src_port,
                          int dst_port) {
  if (!file_) throw InputError(path_ + ": pcap writer is closed");
  if (n > kMaxUdpPayload) throw InputError(path_ + ": UDP payload of " + std::to_string(n) + " bytes is too large");
  if (n > 0 && payload == nullptr) throw InputError(path_ + ": null UDP payload");
  const std::size_t frame = kEthernetBytes + kIpv4Bytes + kUdpBytes + n;
  std::vector<std::uint8_t> b;
  b.reserve(16 + frame);
  // Record header: floor division keeps sub-second parts positive for stamps before 1970.
  std::int64_t sec = stamp_ns / 1000000000;
  std::int64_t rem = stamp_ns % 1000000000;
  if (rem < 0) {
    rem += 1000000000;
    --sec;
  }
  const std::size_t caplen = std::min<std::size_t>(frame, std::size_t(snaplen_));
  put32le(b, std::uint32_t(sec));
  put32le(b, std::uint32_t(rem / 1000));
  put32le(b, std::uint32_t(caplen));
  put32le(b, std::uint32_t(frame));
  // Ethernet: broadcast from a Velodyne-OUI MAC, as the sensors send.
  const std::array<std::uint8_t, 12> macs = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x60, 0x76, 0x88, 0x00, 0x00, 0x01};
  b.insert(b.end(), macs.begin(), macs.end());
  put16be(b, 0x0800);
  // IPv4 192.168.1.201 -> 255.255.255.255, TTL 64, don't fragment.
  const std::size_t ip_start = b.size();
  b.push_back(0x45);
  b.push_back(0);
  put16be(b, std::uint16_t(kIpv4Bytes + kUdpBytes + n));
  put16be(b, ip_id_++);
  put16be(b, 0x4000);
  b.push_back(64);
  b.push_back(17);
  put16be(b, 0);  // checksum, filled below
  const std::array<std::uint8_t, 8> addrs = {192, 168, 1, 201, 255, 255, 255, 255};
  b.insert(b.end(), addrs.begin(), addrs.end());
  std::uint32_t sum = 0;
  for (std::size_t i = ip_start; i < ip_start + kIpv4Bytes; i += 2) sum += (std::uint32_t(b[i]) << 8) | b[i + 1];
  while (sum >> 16) sum = (sum & 0xFFFF) + (sum >> 16);
  const std::uint16_t csum = std::uint16_t(~sum);
  b[ip_start + 10] = std::uint8_t(csum >> 8);
  b[ip_start + 11] = std::uint8_t(csum);
  // UDP, checksum 0 (not computed, allowed for IPv4).
  put16be(b, std::uint16_t(src_port));
  put16be(b, std::uint16_t(dst_port));
  put16be(b, std::uint16_t(kUdpBytes + n));
  put16be(b, 0);
  if (n) b.insert(b.end(), payload, payload + n);
  b.resize(16 + caplen);
  if (std::fwrite(b.data(), 1, b.size(), file_) != b.size())
    throw InputError(path_ + ": write failed after " + std::to_string(packets_) + " packets: " + std::strerror(errno));
  ++packets_;
}

}  // namespace thermomap
