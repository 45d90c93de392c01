#pragma once
// A 256-bit binary descriptor (ORB) as four 64-bit words, and Hamming distance on it.
#include <array>
#include <cstdint>
#include <vector>

namespace thermomap {

struct BinaryDescriptor {
  std::array<std::uint64_t, 4> bits{};
  bool operator==(const BinaryDescriptor& o) const { return bits == o.bits; }
  bool bit(int i) const { return (bits[std::size_t(i >> 6)] >> (i & 63)) & 1u; }
  void setBit(int i, bool v) {
    const std::uint64_t m = std::uint64_t(1) << (i & 63);
    if (v) bits[std::size_t(i >> 6)] |= m; else bits[std::size_t(i >> 6)] &= ~m;
  }
  // From / to 32 bytes in OpenCV's ORB byte order (byte j holds bits 8j..8j+7).
  static BinaryDescriptor fromBytes(const std::uint8_t* bytes);
  void toBytes(std::uint8_t* bytes) const;
};

inline int hamming(const BinaryDescriptor& a, const BinaryDescriptor& b) {
  return __builtin_popcountll(a.bits[0] ^ b.bits[0]) + __builtin_popcountll(a.bits[1] ^ b.bits[1]) +
         __builtin_popcountll(a.bits[2] ^ b.bits[2]) + __builtin_popcountll(a.bits[3] ^ b.bits[3]);
}

// Bitwise majority of a set (ties -> 0): the k-majority centre, the Hamming-space median per bit.
BinaryDescriptor majority(const std::vector<const BinaryDescriptor*>& members);

}  // namespace thermomap
