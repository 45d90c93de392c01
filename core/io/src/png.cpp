// libpng in memory: the project's one PNG encoder/decoder (see png.h).
#include "thermomap/io/png.h"

#include <png.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>

#include "thermomap/io/types.h"

namespace thermomap {
namespace {

struct PngErrorState {
  std::string message;
};
void pngError(png_structp png, png_const_charp msg) {
  auto* st = static_cast<PngErrorState*>(png_get_error_ptr(png));
  if (st) st->message = msg ? msg : "unknown libpng error";
  png_longjmp(png, 1);
}
void pngWarning(png_structp, png_const_charp) {}

struct MemSource {
  const std::uint8_t* data;
  std::size_t size, pos;
};
void readMem(png_structp png, png_bytep out, png_size_t n) {
  auto* src = static_cast<MemSource*>(png_get_io_ptr(png));
  if (src->pos + n > src->size) png_error(png, "truncated PNG data");
  std::memcpy(out, src->data + src->pos, n);
  src->pos += n;
}
void writeMem(png_structp png, png_bytep data, png_size_t n) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + n);
}
void flushMem(png_structp) {}

bool littleEndianHost() {
  const std::uint16_t probe = 1;
  return *reinterpret_cast<const std::uint8_t*>(&probe) == 1;
}

const char* colourTypeName(int ct) {
  switch (ct) {
    case PNG_COLOR_TYPE_GRAY: return "grey";
    case PNG_COLOR_TYPE_GRAY_ALPHA: return "grey+alpha";
    case PNG_COLOR_TYPE_PALETTE: return "palette";
    case PNG_COLOR_TYPE_RGB: return "RGB";
    case PNG_COLOR_TYPE_RGB_ALPHA: return "RGBA";
    default: return "unknown colour type";
  }
}

// One encoder for both pixel formats. `rows` lives in the caller: locals changed after setjmp are
// indeterminate after a longjmp.
std::vector<std::uint8_t> encode(const void* pixels, int width, int height, int bit_depth, int colour_type,
                                 std::size_t row_bytes, int level, int filter, int strategy,
                                 std::vector<png_bytep>& rows) {
  if (width <= 0 || height <= 0) throw std::invalid_argument("encodePng: empty image");
  std::vector<std::uint8_t> out;
  PngErrorState st;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &st, pngError, pngWarning);
  if (!png) throw std::runtime_error("libpng: cannot create a PNG writer");
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    throw std::runtime_error("libpng: cannot create PNG info");
  }
  rows.resize(std::size_t(height));
  for (int y = 0; y < height; ++y)
    rows[std::size_t(y)] = const_cast<png_bytep>(static_cast<const std::uint8_t*>(pixels) + std::size_t(y) * row_bytes);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw std::runtime_error("libpng: encoding failed: " + st.message);
  }
  png_set_write_fn(png, &out, writeMem, flushMem);
  png_set_compression_level(png, std::clamp(level, 0, 9));
  if (filter) png_set_filter(png, PNG_FILTER_TYPE_BASE, filter);
  if (strategy >= 0) png_set_compression_strategy(png, strategy);
  png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), bit_depth, colour_type, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_BASE, PNG_FILTER_TYPE_BASE);
  png_write_info(png, info);
  if (bit_depth == 16 && littleEndianHost()) png_set_swap(png);  // PNG stores 16-bit samples big-endian
  png_write_image(png, rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

// Decodes into gray; on failure returns false with `error` set (no longjmp across C++ objects' lifetimes).
bool decode16(MemSource* src, int& width, int& height, std::vector<std::uint16_t>& gray, std::vector<png_bytep>& rows,
              std::string& error) {
  PngErrorState st;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &st, pngError, pngWarning);
  if (!png) {
    error = "cannot create PNG reader";
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    error = "cannot create PNG info";
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    error = "corrupt PNG: " + st.message;
    return false;
  }
  png_set_read_fn(png, src, readMem);
  png_read_info(png, info);
  png_uint_32 w = 0, h = 0;
  int bit_depth = 0, colour_type = 0, interlace = 0;
  png_get_IHDR(png, info, &w, &h, &bit_depth, &colour_type, &interlace, nullptr, nullptr);
  if (bit_depth != 16 || colour_type != PNG_COLOR_TYPE_GRAY) {
    error = "expected a 16-bit greyscale PNG (raw thermal counts), found bit depth " + std::to_string(bit_depth) +
            ", " + colourTypeName(colour_type);
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  if (w == 0 || h == 0 || w > 65535 || h > 65535) {
    error = "implausible PNG size " + std::to_string(w) + "x" + std::to_string(h);
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  if (littleEndianHost()) png_set_swap(png);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  width = int(w);
  height = int(h);
  gray.assign(std::size_t(w) * h, 0);
  rows.resize(h);
  for (png_uint_32 y = 0; y < h; ++y) rows[y] = reinterpret_cast<png_bytep>(gray.data() + std::size_t(y) * w);
  png_read_image(png, rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

// 8-bit decode: grey as is; RGB(A), grey+alpha and palette converted to grey (ITU-R BT.601 weights, libpng's
// own rgb_to_gray); 16-bit images reduced to their high byte. `channels` gets the file's colour type name.
bool decode8(MemSource* src, int& width, int& height, std::vector<std::uint8_t>& gray, std::vector<png_bytep>& rows,
             std::string& colour, std::string& error) {
  PngErrorState st;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &st, pngError, pngWarning);
  if (!png) {
    error = "cannot create PNG reader";
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    error = "cannot create PNG info";
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    error = "corrupt PNG: " + st.message;
    return false;
  }
  png_set_read_fn(png, src, readMem);
  png_read_info(png, info);
  png_uint_32 w = 0, h = 0;
  int bit_depth = 0, colour_type = 0, interlace = 0;
  png_get_IHDR(png, info, &w, &h, &bit_depth, &colour_type, &interlace, nullptr, nullptr);
  colour = colourTypeName(colour_type);
  if (w == 0 || h == 0 || w > 65535 || h > 65535) {
    error = "implausible PNG size " + std::to_string(w) + "x" + std::to_string(h);
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  if (colour_type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (colour_type == PNG_COLOR_TYPE_GRAY && bit_depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (bit_depth == 16) png_set_strip_16(png);
  if (colour_type & PNG_COLOR_MASK_ALPHA) png_set_strip_alpha(png);
  if (colour_type == PNG_COLOR_TYPE_RGB || colour_type == PNG_COLOR_TYPE_RGB_ALPHA || colour_type == PNG_COLOR_TYPE_PALETTE)
    png_set_rgb_to_gray_fixed(png, 1, -1, -1);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  if (png_get_channels(png, info) != 1 || png_get_bit_depth(png, info) != 8) {
    error = "cannot reduce this PNG to 8-bit grey";
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  width = int(w);
  height = int(h);
  gray.assign(std::size_t(w) * h, 0);
  rows.resize(h);
  for (png_uint_32 y = 0; y < h; ++y) rows[y] = gray.data() + std::size_t(y) * w;
  png_read_image(png, rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

}  // namespace

std::vector<std::uint8_t> encodePng16(const std::uint16_t* gray, int width, int height, int compression_level) {
  // One cheap filter instead of libpng's per-row adaptive search (which costs most of level 1's speed), and
  // run-length matching only: raw 14-bit counts have sensor noise in the low byte, so long LZ77 matches are
  // rare, while the runs of zero differences of smooth or synthetic scenes still compress. Measured on the
  // Duo Pro R frame: as small as the default strategy, faster.
  std::vector<png_bytep> rows;
  return encode(gray, width, height, 16, PNG_COLOR_TYPE_GRAY, std::size_t(width) * 2, compression_level,
                PNG_FILTER_SUB, Z_RLE, rows);
}

void decodePng16(const std::uint8_t* data, std::size_t size, const std::string& what, int& width, int& height,
                 std::vector<std::uint16_t>& gray) {
  if (size < 8 || png_sig_cmp(data, 0, 8) != 0) throw InputError(what + ": not a PNG (bad signature)");
  MemSource src{data, size, 0};
  std::vector<png_bytep> rows;
  std::string error;
  if (!decode16(&src, width, height, gray, rows, error)) throw InputError(what + ": " + error);
}

std::vector<std::uint8_t> encodePngRgb8(const std::uint8_t* rgb, int width, int height, int compression_level) {
  std::vector<png_bytep> rows;
  return encode(rgb, width, height, 8, PNG_COLOR_TYPE_RGB, std::size_t(width) * 3, compression_level, 0, -1, rows);
}

void decodePngGray8(const std::uint8_t* data, std::size_t size, const std::string& what, int& width, int& height,
                    std::vector<std::uint8_t>& gray, std::string* colour_type) {
  if (size < 8 || png_sig_cmp(data, 0, 8) != 0) throw InputError(what + ": not a PNG (bad signature)");
  MemSource src{data, size, 0};
  std::vector<png_bytep> rows;
  std::string error, colour;
  if (!decode8(&src, width, height, gray, rows, colour, error)) throw InputError(what + ": " + error);
  if (colour_type) *colour_type = colour;
}

std::vector<std::uint8_t> encodePngGray8(const std::uint8_t* gray, int width, int height, int compression_level) {
  std::vector<png_bytep> rows;
  return encode(gray, width, height, 8, PNG_COLOR_TYPE_GRAY, std::size_t(width), compression_level, 0, -1, rows);
}

void writePngFile(const std::string& path, const std::vector<std::uint8_t>& png) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> fp(std::fopen(path.c_str(), "wb"), &std::fclose);
  if (!fp) throw InputError(path + ": cannot create PNG: " + std::strerror(errno));
  if (std::fwrite(png.data(), 1, png.size(), fp.get()) != png.size() || std::fflush(fp.get()) != 0)
    throw InputError(path + ": writing PNG failed: " + std::strerror(errno));
}

}  // namespace thermomap
