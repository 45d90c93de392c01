#include "thermomap/loop/binary_descriptor.h"

#include <cstring>

namespace thermomap {

BinaryDescriptor BinaryDescriptor::fromBytes(const std::uint8_t* bytes) {
  BinaryDescriptor d;
  for (int w = 0; w < 4; ++w) {
    std::uint64_t v = 0;
    for (int j = 7; j >= 0; --j) v = (v << 8) | bytes[w * 8 + j];
    d.bits[std::size_t(w)] = v;
  }
  return d;
}

void BinaryDescriptor::toBytes(std::uint8_t* bytes) const {
  for (int w = 0; w < 4; ++w)
    for (int j = 0; j < 8; ++j) bytes[w * 8 + j] = std::uint8_t(bits[std::size_t(w)] >> (8 * j));
}

BinaryDescriptor majority(const std::vector<const BinaryDescriptor*>& members) {
  int count[256];
  std::memset(count, 0, sizeof(count));
  for (const BinaryDescriptor* d : members)
    for (int w = 0; w < 4; ++w) {
      std::uint64_t v = d->bits[std::size_t(w)];
      while (v) {
        const int b = __builtin_ctzll(v);
        ++count[w * 64 + b];
        v &= v - 1;
      }
    }
  BinaryDescriptor c;
  const int half = int(members.size());
  for (int i = 0; i < 256; ++i) c.setBit(i, 2 * count[i] > half);
  return c;
}

}  // namespace thermomap
