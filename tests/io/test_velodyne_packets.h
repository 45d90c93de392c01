#pragma once
// Builds Velodyne data and position packets byte by byte, as the manuals lay them out, so tests know
// every value they decode.
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <vector>

namespace thermomap::testing {

struct Return {
  std::uint16_t distance = 0;  // raw units (2 mm, 4 mm for VLP-32C)
  std::uint8_t reflectivity = 0;
};

// fill(block, channel) gives each of the 12 x 32 measurements; azimuth_centideg(block) each block's azimuth.
inline std::vector<std::uint8_t> makeDataPacket(const std::function<std::uint16_t(int)>& azimuth_centideg,
                                                const std::function<Return(int, int)>& fill,
                                                std::uint32_t top_of_hour_us, std::uint8_t return_byte = 0x37,
                                                std::uint8_t product_byte = 0x22) {
  std::vector<std::uint8_t> p(1206, 0);
  for (int b = 0; b < 12; ++b) {
    std::uint8_t* blk = p.data() + 100 * b;
    blk[0] = 0xFF;
    blk[1] = 0xEE;
    const std::uint16_t az = azimuth_centideg(b);
    blk[2] = std::uint8_t(az);
    blk[3] = std::uint8_t(az >> 8);
    for (int c = 0; c < 32; ++c) {
      const Return r = fill(b, c);
      blk[4 + 3 * c] = std::uint8_t(r.distance);
      blk[5 + 3 * c] = std::uint8_t(r.distance >> 8);
      blk[6 + 3 * c] = r.reflectivity;
    }
  }
  for (int i = 0; i < 4; ++i) p[1200 + i] = std::uint8_t(top_of_hour_us >> (8 * i));
  p[1204] = return_byte;
  p[1205] = product_byte;
  return p;
}

// A single-return VLP-16 packet whose block b has azimuth start + b * step (centidegrees, wrapped).
inline std::vector<std::uint8_t> makeVlp16Packet(int start_centideg, int step_centideg, std::uint32_t toh_us,
                                                 const std::function<Return(int, int)>& fill,
                                                 std::uint8_t product_byte = 0x22) {
  return makeDataPacket([&](int b) { return std::uint16_t(((start_centideg + b * step_centideg) % 36000 + 36000) % 36000); },
                        fill, toh_us, 0x37, product_byte);
}

inline std::vector<std::uint8_t> makePositionPacket(std::uint32_t toh_us, std::uint8_t pps, const std::string& nmea) {
  std::vector<std::uint8_t> p(512, 0);
  for (int i = 0; i < 4; ++i) p[198 + i] = std::uint8_t(toh_us >> (8 * i));
  p[202] = pps;
  for (std::size_t i = 0; i < nmea.size() && 206 + i < 512; ++i) p[206 + i] = std::uint8_t(nmea[i]);
  return p;
}

// "$" + body + "*" + checksum.
inline std::string nmeaWithChecksum(const std::string& body) {
  unsigned sum = 0;
  for (char c : body) sum ^= static_cast<unsigned char>(c);
  char buf[8];
  std::snprintf(buf, sizeof buf, "*%02X", sum);
  return "$" + body + buf;
}

inline std::vector<std::uint8_t> readFileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<std::uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

inline void writeFileBytes(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

}  // namespace thermomap::testing
