#pragma once
// Small libpng helpers for the map store (16-bit frames as blobs) and the OBJ colormap strip.
#include <cstdint>
#include <string>
#include <vector>

namespace thermomap::detail {

std::vector<std::uint8_t> encodePng16(const std::uint16_t* gray, int width, int height, int compression_level = 1);
// Throws InputError naming `what` on a malformed or non-16-bit-grey PNG.
void decodePng16(const std::uint8_t* data, std::size_t size, const std::string& what, int& width, int& height,
                 std::vector<std::uint16_t>& gray);
void writePngRgb8(const std::string& path, const std::uint8_t* rgb, int width, int height);

}  // namespace thermomap::detail
