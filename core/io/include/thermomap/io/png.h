#pragma once
// The project's one PNG codec (libpng), in memory: 16-bit grey (raw thermal counts, lossless, e.g. frames in
// session folders, FLIR FFF records and map.tmdb blobs) and 8-bit RGB (plots, colormap strips). The thermal
// image files of thermal_image.h go through it; libpng stays private to tm_io.
#include <cstdint>
#include <string>
#include <vector>

namespace thermomap {

// Lossless 16-bit grey PNG of width*height samples (row-major). compression_level 0..9 (zlib); 1 is ~3x faster
// than the default and only a little larger, which matters at 30 frames/s of 640x512.
std::vector<std::uint8_t> encodePng16(const std::uint16_t* gray, int width, int height, int compression_level = 1);

// Decodes a 16-bit grey PNG (interlaced or not). Throws InputError starting with `what` on a bad signature,
// corrupt or truncated data, another bit depth or colour type (both named: an 8-bit frame has lost its
// radiometry) or an implausible size.
void decodePng16(const std::uint8_t* data, std::size_t size, const std::string& what, int& width, int& height,
                 std::vector<std::uint16_t>& gray);
// The same through libpng alone (decodePng16 reads plain non-interlaced files with libdeflate when the build has
// it, and gives every other file to libpng): for the tests.
void decodePng16Libpng(const std::uint8_t* data, std::size_t size, const std::string& what, int& width, int& height,
                       std::vector<std::uint16_t>& gray);

// 8-bit RGB PNG of width*height pixels (3 bytes each, row-major).
std::vector<std::uint8_t> encodePngRgb8(const std::uint8_t* rgb, int width, int height, int compression_level = 6);

// Any 8-bit PNG as 8-bit grey (camera images of datasets such as KITTI): grey as is, RGB/RGBA/palette converted
// with the BT.601 weights, 16-bit reduced to the high byte. `colour_type` (optional) gets the file's colour type
// ("grey", "RGB", ...). Throws InputError starting with `what` on a bad signature or corrupt data.
void decodePngGray8(const std::uint8_t* data, std::size_t size, const std::string& what, int& width, int& height,
                    std::vector<std::uint8_t>& gray, std::string* colour_type = nullptr);
// 8-bit grey PNG of width*height samples.
std::vector<std::uint8_t> encodePngGray8(const std::uint8_t* gray, int width, int height, int compression_level = 6);

// Writes encoded bytes to path; InputError naming the file when it cannot be written.
void writePngFile(const std::string& path, const std::vector<std::uint8_t>& png);

}  // namespace thermomap
