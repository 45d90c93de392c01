// libpng in memory: the project's one PNG encoder/decoder (see png.h).
#include "thermomap/io/png.h"

#include <png.h>
#include <zlib.h>
#ifdef THERMOMAP_HAVE_LIBDEFLATE
#include <libdeflate.h>
#endif

#include <algorithm>
#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstdlib>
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
  // Room for the image stored uncompressed (what a frame's PNG stays below): appended chunk by chunk, the vector
  // grew by doubling through fresh pages (a tenth of a run's page faults, on the map store's thread).
  out.reserve(row_bytes * std::size_t(height) + std::size_t(height) + 4096);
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

#ifdef THERMOMAP_HAVE_LIBDEFLATE
std::uint32_t be32(const std::uint8_t* p) {
  return std::uint32_t(p[0]) << 24 | std::uint32_t(p[1]) << 16 | std::uint32_t(p[2]) << 8 | std::uint32_t(p[3]);
}

// The plain case of a thermal frame, decoded with libdeflate instead of libpng + zlib: a non-interlaced 16-bit grey
// PNG whose chunks all pass their CRC, IDATs consecutive, no other critical chunk, the zlib stream exactly the
// image's filtered rows. Reading a session's 640x512 frames spent more of the run's CPU in zlib's inflate, its
// Adler-32 and CRC-32 and libpng's row handling than in the local map's normals (docs/tracking-speed.md,
// session 13); libdeflate inflates the same stream about twice as fast, with the same checks. Anything else
// (or any error) returns false and the file goes through libpng, which then decodes it or names the error: the
// same pixels either way.
bool decode16Plain(const std::uint8_t* data, std::size_t size, int& width, int& height,
                   std::vector<std::uint16_t>& gray) {
  std::size_t pos = 8;
  std::uint32_t w = 0, h = 0;
  const std::uint8_t* idat = nullptr;  // the one IDAT's data, or the concatenated IDATs in `joined`
  std::size_t idat_len = 0, idats = 0;
  bool after_idat = false, ended = false;
  thread_local std::vector<std::uint8_t> joined, raw;
  while (!ended) {
    if (size - pos < 12) return false;
    const std::uint32_t len = be32(data + pos);
    if (len > 0x7fffffffu || size - pos - 12 < len) return false;
    const std::uint8_t* type = data + pos + 4;
    const std::uint8_t* body = type + 4;
    if (std::uint32_t(libdeflate_crc32(0, type, len + 4)) != be32(body + len)) return false;
    const bool is_idat = std::memcmp(type, "IDAT", 4) == 0;
    if (pos == 8) {  // IHDR first: 16-bit grey, deflate, filter method 0, not interlaced
      if (std::memcmp(type, "IHDR", 4) != 0 || len != 13 || body[8] != 16 || body[9] != 0 || body[10] != 0 ||
          body[11] != 0 || body[12] != 0)
        return false;
      w = be32(body);
      h = be32(body + 4);
      if (w == 0 || h == 0 || w > 65535 || h > 65535) return false;
    } else if (is_idat) {
      if (after_idat) return false;  // IDATs must be consecutive
      if (idats == 0) {
        idat = body;
        idat_len = len;
      } else {
        if (idats == 1) joined.assign(idat, idat + idat_len);
        joined.insert(joined.end(), body, body + len);
      }
      ++idats;
    } else {
      if (idats > 0) after_idat = true;
      if (std::memcmp(type, "IEND", 4) == 0) ended = true;
      else if (!(type[0] & 0x20)) return false;  // another critical chunk (PLTE, or one unknown to us): libpng's call
    }
    pos += 12 + std::size_t(len);
  }
  if (idats == 0) return false;
  if (idats > 1) {
    idat = joined.data();
    idat_len = joined.size();
  }
  const std::size_t row = 2 * std::size_t(w), stride = row + 1;
  raw.resize(stride * h);
  struct Free {
    void operator()(libdeflate_decompressor* d) const { libdeflate_free_decompressor(d); }
  };
  thread_local std::unique_ptr<libdeflate_decompressor, Free> dec(libdeflate_alloc_decompressor());
  if (!dec) return false;
  std::size_t in_used = 0, out_used = 0;
  if (libdeflate_zlib_decompress_ex(dec.get(), idat, idat_len, raw.data(), raw.size(), &in_used, &out_used) !=
          LIBDEFLATE_SUCCESS ||
      in_used != idat_len || out_used != raw.size())
    return false;
  // Undo the filters in place (2 bytes per pixel: each byte adds to the one two before it, or above it), each row
  // then read out as big-endian samples. No filter and Sub (the encoder's choice: encodePng16) read out in the
  // same pass.
  width = int(w);
  height = int(h);
  gray.resize(std::size_t(w) * h);
  for (std::uint32_t y = 0; y < h; ++y) {
    std::uint8_t* r = raw.data() + std::size_t(y) * stride + 1;
    const std::uint8_t* up = y > 0 ? r - stride : nullptr;
    std::uint16_t* out = gray.data() + std::size_t(y) * w;
    const std::uint8_t filter = r[-1];
    if (filter == 0 || filter == 1) {
      std::uint8_t hi = 0, lo = 0;
      for (std::uint32_t x = 0; x < w; ++x) {
        if (filter == 1) {
          hi = std::uint8_t(hi + r[2 * x]);
          lo = std::uint8_t(lo + r[2 * x + 1]);
          r[2 * x] = hi;
          r[2 * x + 1] = lo;
        } else {
          hi = r[2 * x];
          lo = r[2 * x + 1];
        }
        out[x] = std::uint16_t(hi << 8 | lo);
      }
      continue;
    }
    switch (filter) {
      case 2:
        if (up)
          for (std::size_t i = 0; i < row; ++i) r[i] = std::uint8_t(r[i] + up[i]);
        break;
      case 3:
        for (std::size_t i = 0; i < row; ++i) {
          const unsigned a = i >= 2 ? r[i - 2] : 0, b = up ? up[i] : 0;
          r[i] = std::uint8_t(r[i] + ((a + b) >> 1));
        }
        break;
      case 4:
        for (std::size_t i = 0; i < row; ++i) {
          const int a = i >= 2 ? r[i - 2] : 0, b = up ? up[i] : 0, c = up && i >= 2 ? up[i - 2] : 0;
          const int pa = std::abs(b - c), pb = std::abs(a - c), pc = std::abs(a + b - 2 * c);
          r[i] = std::uint8_t(r[i] + (pa <= pb && pa <= pc ? a : pb <= pc ? b : c));
        }
        break;
      default: return false;
    }
    for (std::uint32_t x = 0; x < w; ++x) out[x] = std::uint16_t(r[2 * x] << 8 | r[2 * x + 1]);
  }
  return true;
}
#endif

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
#ifdef THERMOMAP_HAVE_LIBDEFLATE
  if (decode16Plain(data, size, width, height, gray)) return;
#endif
  decodePng16Libpng(data, size, what, width, height, gray);
}

void decodePng16Libpng(const std::uint8_t* data, std::size_t size, const std::string& what, int& width, int& height,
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
