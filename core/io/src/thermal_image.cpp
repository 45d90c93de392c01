// 16-bit PNG (through io/png.h) and TIFF (libtiff) thermal frames, read and written without any rescaling.
#include "thermomap/io/thermal_image.h"

#include <tiffio.h>

#include <algorithm>
#include <cerrno>
#include <csetjmp>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>

#include "thermomap/io/png.h"

namespace thermomap {
namespace {

bool hasSignature(const std::string& path, const unsigned char* sig, std::size_t n) {
  std::ifstream f(path, std::ios::binary);
  std::vector<unsigned char> buf(n);
  if (!f.read(reinterpret_cast<char*>(buf.data()), std::streamsize(n))) return false;
  return std::equal(buf.begin(), buf.end(), sig);
}

std::string lowerExtension(const std::string& path) {
  auto dot = path.find_last_of('.');
  auto slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

void checkFrame(const ThermalFrame& frame, const std::string& path) {
  if (frame.width <= 0 || frame.height <= 0 || frame.counts.size() != std::size_t(frame.width) * frame.height)
    throw InputError(path + ": cannot write a " + std::to_string(frame.width) + "x" + std::to_string(frame.height) +
                     " frame holding " + std::to_string(frame.counts.size()) + " counts");
}

// ---------- TIFF ----------

thread_local std::string g_tiff_error;

void tiffErrorHandler(const char* module, const char* fmt, va_list ap) {
  char buf[512];
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  if (!g_tiff_error.empty()) g_tiff_error += "; ";
  if (module) g_tiff_error += std::string(module) + ": ";
  g_tiff_error += buf;
}

struct TiffHandlers {
  TiffHandlers() {
    g_tiff_error.clear();
    prev_error_ = TIFFSetErrorHandler(tiffErrorHandler);
    prev_warning_ = TIFFSetWarningHandler(nullptr);
  }
  ~TiffHandlers() {
    TIFFSetErrorHandler(prev_error_);
    TIFFSetWarningHandler(prev_warning_);
  }
  TIFFErrorHandler prev_error_;
  TIFFErrorHandler prev_warning_;
};

struct TiffCloser {
  void operator()(TIFF* t) const {
    if (t) TIFFClose(t);
  }
};

}  // namespace

ThermalFrame decodeThermalPng(const std::uint8_t* data, std::size_t size, const std::string& what) {
  ThermalFrame frame;
  decodePng16(data, size, what, frame.width, frame.height, frame.counts);
  return frame;
}

ThermalFrame readThermalPng(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open PNG: " + std::strerror(errno));
  // The file in one read into a buffer kept by the thread (an istreambuf_iterator copy went byte by byte, with a
  // growing vector: ~4.6 M instructions per 640x512 frame); byte by byte only where the size is not known.
  thread_local std::vector<std::uint8_t> bytes;
  bytes.clear();
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  if (size >= 0 && in) {
    bytes.resize(std::size_t(size));
    in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(size));
    bytes.resize(std::size_t(in.gcount()));
    if (!in.bad() && in.peek() != std::ifstream::traits_type::eof())  // grew while read: the rest too
      bytes.insert(bytes.end(), std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  } else {
    in.clear();
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  if (in.bad()) throw InputError(path + ": reading PNG failed: " + std::strerror(errno));
  static const unsigned char kSig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (bytes.size() < 8 || std::memcmp(bytes.data(), kSig, 8) != 0)
    throw InputError(path + ": not a PNG file (bad signature)");
  return decodeThermalPng(bytes.data(), bytes.size(), path);
}

void writeThermalPng(const std::string& path, const ThermalFrame& frame, int compression_level) {
  checkFrame(frame, path);
  writePngFile(path, encodePng16(frame.counts.data(), frame.width, frame.height, compression_level));
}

ThermalFrame readThermalTiff(const std::string& path) {
  TiffHandlers handlers;
  std::unique_ptr<TIFF, TiffCloser> tif(TIFFOpen(path.c_str(), "r"));
  if (!tif) throw InputError(path + ": cannot open TIFF" + (g_tiff_error.empty() ? "" : ": " + g_tiff_error));
  std::uint32_t w = 0, h = 0;
  std::uint16_t bps = 0, spp = 1, fmt = SAMPLEFORMAT_UINT, planar = PLANARCONFIG_CONTIG;
  TIFFGetField(tif.get(), TIFFTAG_IMAGEWIDTH, &w);
  TIFFGetField(tif.get(), TIFFTAG_IMAGELENGTH, &h);
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_BITSPERSAMPLE, &bps);
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_SAMPLESPERPIXEL, &spp);
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_SAMPLEFORMAT, &fmt);
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_PLANARCONFIG, &planar);
  if (bps != 16 || spp != 1)
    throw InputError(path + ": expected a 16-bit single-channel TIFF (raw thermal counts), found " +
                     std::to_string(bps) + " bits x " + std::to_string(spp) + " samples per pixel");
  if (fmt != SAMPLEFORMAT_UINT && fmt != SAMPLEFORMAT_INT)
    throw InputError(path + ": expected integer samples, found TIFF sample format " + std::to_string(fmt));
  if (w == 0 || h == 0 || w > 65535 || h > 65535)
    throw InputError(path + ": implausible TIFF size " + std::to_string(w) + "x" + std::to_string(h));
  ThermalFrame frame;
  frame.width = int(w);
  frame.height = int(h);
  frame.counts.assign(std::size_t(w) * h, 0);
  auto fail = [&](const std::string& what) {
    throw InputError(path + ": " + what + (g_tiff_error.empty() ? "" : ": " + g_tiff_error));
  };
  if (TIFFIsTiled(tif.get())) {
    std::uint32_t tw = 0, th = 0;
    TIFFGetField(tif.get(), TIFFTAG_TILEWIDTH, &tw);
    TIFFGetField(tif.get(), TIFFTAG_TILELENGTH, &th);
    if (tw == 0 || th == 0) fail("bad TIFF tile size");
    std::vector<std::uint16_t> tile(std::size_t(tw) * th);
    for (std::uint32_t ty = 0; ty < h; ty += th)
      for (std::uint32_t tx = 0; tx < w; tx += tw) {
        if (TIFFReadTile(tif.get(), tile.data(), tx, ty, 0, 0) < 0)
          fail("cannot read tile at (" + std::to_string(tx) + ", " + std::to_string(ty) + ")");
        for (std::uint32_t y = ty; y < std::min(h, ty + th); ++y)
          for (std::uint32_t x = tx; x < std::min(w, tx + tw); ++x)
            frame.counts[std::size_t(y) * w + x] = tile[std::size_t(y - ty) * tw + (x - tx)];
      }
  } else {
    const tmsize_t line = TIFFScanlineSize(tif.get());
    if (line < tmsize_t(w * 2)) fail("unexpected TIFF scanline size " + std::to_string(line));
    std::vector<std::uint8_t> buf(static_cast<std::size_t>(line));
    for (std::uint32_t y = 0; y < h; ++y) {
      if (TIFFReadScanline(tif.get(), buf.data(), y, 0) < 0) fail("cannot read row " + std::to_string(y));
      std::memcpy(frame.counts.data() + std::size_t(y) * w, buf.data(), std::size_t(w) * 2);
    }
  }
  return frame;
}

void writeThermalTiff(const std::string& path, const ThermalFrame& frame, bool compress) {
  checkFrame(frame, path);
  TiffHandlers handlers;
  std::unique_ptr<TIFF, TiffCloser> tif(TIFFOpen(path.c_str(), "w"));
  if (!tif) throw InputError(path + ": cannot create TIFF" + (g_tiff_error.empty() ? "" : ": " + g_tiff_error));
  TIFF* t = tif.get();
  TIFFSetField(t, TIFFTAG_IMAGEWIDTH, std::uint32_t(frame.width));
  TIFFSetField(t, TIFFTAG_IMAGELENGTH, std::uint32_t(frame.height));
  TIFFSetField(t, TIFFTAG_BITSPERSAMPLE, 16);
  TIFFSetField(t, TIFFTAG_SAMPLESPERPIXEL, 1);
  TIFFSetField(t, TIFFTAG_SAMPLEFORMAT, SAMPLEFORMAT_UINT);
  TIFFSetField(t, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
  TIFFSetField(t, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
  TIFFSetField(t, TIFFTAG_COMPRESSION, compress ? COMPRESSION_LZW : COMPRESSION_NONE);
  if (compress) TIFFSetField(t, TIFFTAG_PREDICTOR, PREDICTOR_HORIZONTAL);
  TIFFSetField(t, TIFFTAG_ROWSPERSTRIP, TIFFDefaultStripSize(t, 0));
  std::vector<std::uint16_t> row(std::size_t(frame.width));
  for (int y = 0; y < frame.height; ++y) {
    // TIFFWriteScanline may modify the buffer (predictor), so hand it a copy.
    std::copy_n(frame.counts.data() + std::size_t(y) * frame.width, frame.width, row.data());
    if (TIFFWriteScanline(t, row.data(), std::uint32_t(y), 0) < 0)
      throw InputError(path + ": writing TIFF row " + std::to_string(y) + " failed: " + g_tiff_error);
  }
  TIFF* raw = tif.release();
  TIFFClose(raw);
  if (!g_tiff_error.empty()) throw InputError(path + ": writing TIFF failed: " + g_tiff_error);
}

ThermalFrame readThermalImage(const std::string& path) {
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  static const unsigned char kTiffLE[4] = {'I', 'I', 42, 0};
  static const unsigned char kTiffBE[4] = {'M', 'M', 0, 42};
  if (hasSignature(path, kPng, 8)) return readThermalPng(path);
  if (hasSignature(path, kTiffLE, 4) || hasSignature(path, kTiffBE, 4)) return readThermalTiff(path);
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot open thermal image: " + std::strerror(errno));
  throw InputError(path + ": not a PNG or TIFF file (unrecognised signature)");
}

void writeThermalImage(const std::string& path, const ThermalFrame& frame) {
  const std::string ext = lowerExtension(path);
  if (ext == "png")
    writeThermalPng(path, frame);
  else if (ext == "tif" || ext == "tiff")
    writeThermalTiff(path, frame);
  else
    throw InputError(path + ": unknown thermal image extension '" + ext + "' (expected .png, .tif or .tiff)");
}

}  // namespace thermomap
