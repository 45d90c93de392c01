#include "png_util.h"

#include <png.h>

#include <csetjmp>
#include <cstdio>
#include <cstring>

#include "thermomap/io/types.h"

namespace thermomap::detail {
namespace {

struct MemWriter {
  std::vector<std::uint8_t>* out;
};
void writeCb(png_structp png, png_bytep data, png_size_t len) {
  auto* w = static_cast<MemWriter*>(png_get_io_ptr(png));
  w->out->insert(w->out->end(), data, data + len);
}
void flushCb(png_structp) {}

struct MemReader {
  const std::uint8_t* data;
  std::size_t size, pos;
};
void readCb(png_structp png, png_bytep out, png_size_t len) {
  auto* r = static_cast<MemReader*>(png_get_io_ptr(png));
  if (r->pos + len > r->size) png_error(png, "truncated PNG data");
  std::memcpy(out, r->data + r->pos, len);
  r->pos += len;
}

}  // namespace

std::vector<std::uint8_t> encodePng16(const std::uint16_t* gray, int width, int height, int compression_level) {
  std::vector<std::uint8_t> out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) throw std::runtime_error("libpng: out of memory");
  std::vector<std::uint8_t> row(std::size_t(width) * 2);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw std::runtime_error("libpng: encoding a 16-bit frame failed");
  }
  MemWriter w{&out};
  png_set_write_fn(png, &w, writeCb, flushCb);
  png_set_compression_level(png, compression_level);
  png_set_filter(png, 0, PNG_FILTER_SUB);
  png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), 16, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < height; ++y) {
    const std::uint16_t* src = gray + std::size_t(y) * width;
    for (int x = 0; x < width; ++x) {  // PNG is big-endian
      row[2 * x] = std::uint8_t(src[x] >> 8);
      row[2 * x + 1] = std::uint8_t(src[x] & 0xff);
    }
    png_write_row(png, row.data());
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

void decodePng16(const std::uint8_t* data, std::size_t size, const std::string& what, int& width, int& height,
                 std::vector<std::uint16_t>& gray) {
  if (size < 8 || png_sig_cmp(data, 0, 8) != 0) throw InputError(what + ": not a PNG (bad signature)");
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) throw std::runtime_error("libpng: out of memory");
  std::string error;
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw InputError(what + ": corrupt PNG data");
  }
  MemReader r{data, size, 0};
  png_set_read_fn(png, &r, readCb);
  png_read_info(png, info);
  const int depth = png_get_bit_depth(png, info);
  const int type = png_get_color_type(png, info);
  if (depth != 16 || type != PNG_COLOR_TYPE_GRAY) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw InputError(what + ": expected a 16-bit grey PNG, found bit depth " + std::to_string(depth) +
                     ", colour type " + std::to_string(type));
  }
  width = int(png_get_image_width(png, info));
  height = int(png_get_image_height(png, info));
  gray.assign(std::size_t(width) * height, 0);
  std::vector<std::uint8_t> row(std::size_t(width) * 2);
  for (int y = 0; y < height; ++y) {
    png_read_row(png, row.data(), nullptr);
    std::uint16_t* dst = gray.data() + std::size_t(y) * width;
    for (int x = 0; x < width; ++x) dst[x] = std::uint16_t(row[2 * x] << 8 | row[2 * x + 1]);
  }
  png_destroy_read_struct(&png, &info, nullptr);
}

void writePngRgb8(const std::string& path, const std::uint8_t* rgb, int width, int height) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw InputError(path + ": cannot open for writing");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    std::fclose(f);
    throw std::runtime_error("libpng: out of memory");
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(f);
    throw InputError(path + ": writing the PNG failed");
  }
  png_init_io(png, f);
  png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < height; ++y) png_write_row(png, const_cast<png_bytep>(rgb + std::size_t(y) * width * 3));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fclose(f) != 0) throw InputError(path + ": closing the PNG failed");
}

}  // namespace thermomap::detail
