// FLIR FFF / SEQ reader (and a small encoder for tests). Offsets follow the FFF layout as documented by
// ExifTool's FLIR module; every read is bounds-checked and reported with the file offset.
#include "thermomap/io/flir_fff.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include <charls/charls.h>

#include "thermomap/io/png.h"
#include "thermomap/io/thermal_image.h"

namespace thermomap {
namespace {

constexpr std::size_t kHeaderSize = 64;
constexpr std::size_t kEntrySize = 32;
constexpr std::uint16_t kRecordRawData = 1;
constexpr std::uint16_t kRecordCameraInfo = 32;

// Camera-info record offsets.
constexpr std::size_t kCiEmissivity = 0x20, kCiObjectDistance = 0x24, kCiReflectedTemp = 0x28,
                      kCiAtmosphericTemp = 0x2c, kCiIrWindowTemp = 0x30, kCiIrWindowTrans = 0x34,
                      kCiHumidity = 0x3c, kCiR1 = 0x58, kCiB = 0x5c, kCiF = 0x60, kCiAlpha1 = 0x70,
                      kCiAlpha2 = 0x74, kCiBeta1 = 0x78, kCiBeta2 = 0x7c, kCiX = 0x80, kCiModel = 0xd4,
                      kCiPart = 0xf4, kCiSerial = 0x104, kCiSoftware = 0x114, kCiO = 0x308, kCiR2 = 0x30c,
                      kCiRawMedian = 0x338, kCiRawRange = 0x33c, kCiMinSize = 0x340,
                      kCiDateTime = 0x384, kCiDateTimeEnd = 0x38e;

std::string hexOffset(std::size_t off) {
  std::ostringstream s;
  s << "offset " << off << " (0x" << std::hex << off << ")";
  return s.str();
}

// Bounds-checked view of bytes with a byte order.
struct Reader {
  const std::uint8_t* data;
  std::size_t size;
  bool big_endian;
  const std::string* what;
  std::size_t base;  // file offset of data[0], for messages

  void need(std::size_t off, std::size_t n, const char* field) const {
    if (off > size || n > size - off)
      throw InputError(*what + ": " + field + " at " + hexOffset(base + off) + " runs past the end of the data (" +
                       std::to_string(size) + " bytes)");
  }
  std::uint16_t u16(std::size_t off, const char* field) const {
    need(off, 2, field);
    const std::uint8_t* p = data + off;
    return big_endian ? std::uint16_t(p[0] << 8 | p[1]) : std::uint16_t(p[1] << 8 | p[0]);
  }
  std::uint32_t u32(std::size_t off, const char* field) const {
    need(off, 4, field);
    const std::uint8_t* p = data + off;
    return big_endian ? (std::uint32_t(p[0]) << 24 | std::uint32_t(p[1]) << 16 | std::uint32_t(p[2]) << 8 | p[3])
                      : (std::uint32_t(p[3]) << 24 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[1]) << 8 | p[0]);
  }
  std::int32_t i32(std::size_t off, const char* field) const { return std::int32_t(u32(off, field)); }
  double f32(std::size_t off, const char* field) const {
    std::uint32_t bits = u32(off, field);
    float f;
    std::memcpy(&f, &bits, 4);
    return double(f);
  }
  std::string str(std::size_t off, std::size_t n, const char* field) const {
    need(off, n, field);
    const char* p = reinterpret_cast<const char*>(data + off);
    return std::string(p, strnlen(p, n));
  }
};

// A record's leading uint16 reads 2 in its own byte order.
bool recordBigEndian(const std::uint8_t* p, std::size_t n, const std::string& what, std::size_t file_off,
                     const char* record) {
  if (n < 2)
    throw InputError(what + ": " + record + " record at " + hexOffset(file_off) + " is too short (" +
                     std::to_string(n) + " bytes)");
  const std::uint16_t be = std::uint16_t(p[0] << 8 | p[1]);
  const std::uint16_t le = std::uint16_t(p[1] << 8 | p[0]);
  if (be == 2) return true;
  if (le == 2) return false;
  // Some writers put a larger value there; ExifTool's rule is "a big value means the other byte order".
  return be < 0x100;
}

std::vector<std::uint8_t> readWholeFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot open: " + std::strerror(errno));
  std::vector<std::uint8_t> buf((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (f.bad()) throw InputError(path + ": read error");
  if (buf.empty()) throw InputError(path + ": empty file (expected a FLIR FFF record)");
  return buf;
}

// Writer helpers for encodeFlirFff.
struct Writer {
  std::vector<std::uint8_t>& out;
  bool big_endian;
  void u16(std::size_t off, std::uint16_t v) {
    if (big_endian) {
      out[off] = std::uint8_t(v >> 8), out[off + 1] = std::uint8_t(v);
    } else {
      out[off] = std::uint8_t(v), out[off + 1] = std::uint8_t(v >> 8);
    }
  }
  void u32(std::size_t off, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) {
      const std::uint8_t b = std::uint8_t(v >> (8 * i));
      out[off + (big_endian ? 3 - i : i)] = b;
    }
  }
  void f32(std::size_t off, double v) {
    const float f = float(v);
    std::uint32_t bits;
    std::memcpy(&bits, &f, 4);
    u32(off, bits);
  }
  void str(std::size_t off, std::size_t n, const std::string& s) {
    std::memcpy(out.data() + off, s.data(), std::min(n - 1, s.size()));
  }
};


// A CSQ raw record holds a JPEG-LS stream (SOI FF D8, then SOF55 FF F7) of 16-bit samples after its header.
bool isJpegLs(const std::uint8_t* p, std::size_t n) {
  return n >= 4 && p[0] == 0xff && p[1] == 0xd8 && p[2] == 0xff && p[3] == 0xf7;
}

// `w` x `h` is the raw record's size: checked against the stream's header before any allocation.
ThermalFrame decodeJpegLs(const std::uint8_t* p, std::size_t n, const std::string& what, int w, int h) {
  try {
    charls::jpegls_decoder dec;
    dec.source(p, n);
    dec.read_header();
    const charls::frame_info fi = dec.frame_info();
    if (fi.component_count != 1 || fi.bits_per_sample <= 8 || fi.bits_per_sample > 16)
      throw InputError(what + ": JPEG-LS raw image has " + std::to_string(fi.component_count) + " component(s) of " +
                       std::to_string(fi.bits_per_sample) + " bits (expected 1 component of 9..16 bits)");
    if (fi.width != std::uint32_t(w) || fi.height != std::uint32_t(h))
      throw InputError(what + " is " + std::to_string(fi.width) + "x" + std::to_string(fi.height) +
                       " but the raw record says " + std::to_string(w) + "x" + std::to_string(h));
    ThermalFrame f;
    f.width = int(fi.width);
    f.height = int(fi.height);
    f.counts.resize(std::size_t(fi.width) * fi.height);
    dec.decode(f.counts);
    return f;
  } catch (const charls::jpegls_error& e) {
    throw InputError(what + ": corrupt JPEG-LS raw image: " + e.what());
  }
}

}  // namespace

Radiometry FlirFrame::radiometry() const {
  Radiometry r;
  r.mode = Radiometry::Mode::Planck;
  r.planck = camera.planck;
  r.emissivity = camera.emissivity;
  r.reflected_temp_k = camera.reflected_temp_k;
  return r;
}

FlirFrame parseFlirFff(const std::uint8_t* data, std::size_t size, const std::string& what, std::size_t base) {
  if (size < kHeaderSize)
    throw InputError(what + ": " + std::to_string(size) + " bytes at " + hexOffset(base) +
                     " are too few for an FFF header (64 bytes)");
  if (std::memcmp(data, "FFF\0", 4) != 0 && std::memcmp(data, "AFF\0", 4) != 0)
    throw InputError(what + ": no FFF signature at " + hexOffset(base) + " (expected \"FFF\\0\")");
  FlirFrame frame;
  frame.record_offset = base;
  Reader hdr{data, size, true, &what, base};
  std::uint32_t version = hdr.u32(20, "FFF format version");
  if (version < 100 || version >= 200) {
    hdr.big_endian = false;
    version = hdr.u32(20, "FFF format version");
    if (version < 100 || version >= 200)
      throw InputError(what + ": unsupported FFF format version at " + hexOffset(base + 20) +
                       " (expected 100..199 in either byte order)");
  }
  frame.header_big_endian = hdr.big_endian;
  const std::uint32_t dir_off = hdr.u32(24, "directory offset");
  const std::uint32_t entries = hdr.u32(28, "directory entry count");
  if (entries > 4096)
    throw InputError(what + ": implausible directory entry count " + std::to_string(entries) + " at " +
                     hexOffset(base + 28));
  hdr.need(dir_off, std::size_t(entries) * kEntrySize, "record directory");

  std::size_t end = std::size_t(dir_off) + std::size_t(entries) * kEntrySize;
  bool have_raw = false;
  for (std::uint32_t i = 0; i < entries; ++i) {
    const std::size_t e = dir_off + std::size_t(i) * kEntrySize;
    const std::uint16_t type = hdr.u16(e, "directory entry type");
    if (type == 0) continue;  // unused slot
    const std::uint32_t off = hdr.u32(e + 12, "record offset");
    const std::uint32_t len = hdr.u32(e + 16, "record length");
    hdr.need(off, len, ("record of type " + std::to_string(type)).c_str());
    end = std::max(end, std::size_t(off) + len);
    const std::uint8_t* rec = data + off;
    if (type == kRecordRawData && !have_raw) {
      Reader r{rec, len, recordBigEndian(rec, len, what, base + off, "raw data"), &what, base + off};
      frame.raw_big_endian = r.big_endian;
      const int w = r.u16(2, "raw image width");
      const int h = r.u16(4, "raw image height");
      if (w <= 0 || h <= 0)
        throw InputError(what + ": raw image size " + std::to_string(w) + "x" + std::to_string(h) + " at " +
                         hexOffset(base + off + 2));
      static const std::uint8_t kPngSig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
      const std::uint8_t kJpegLsSig[4] = {0xff, 0xd8, 0xff, 0xf7};
      // CSQ writers put the JPEG-LS stream right after the 32-byte record header; look further in if not.
      const std::uint8_t* jls = len > 32 ? std::search(rec + 32, rec + len, kJpegLsSig, kJpegLsSig + 4) : rec + len;
      if (jls != rec + len && isJpegLs(jls, std::size_t(rec + len - jls))) {
        const std::size_t at = base + off + std::size_t(jls - rec);
        frame.raw = decodeJpegLs(jls, std::size_t(rec + len - jls), what + " (JPEG-LS raw image at " + hexOffset(at) + ")",
                                 w, h);
        frame.raw_was_jpegls = true;
      } else if (len >= 40 && std::memcmp(rec + 32, kPngSig, 8) == 0) {
        frame.raw = decodeThermalPng(rec + 32, len - 32, what + " (PNG raw image at " + hexOffset(base + off + 32) + ")");
        // FLIR writes the PNG's 16-bit samples little-endian, against the PNG rule: swap them back.
        for (auto& v : frame.raw.counts) v = std::uint16_t(v >> 8 | v << 8);
        frame.raw_was_png = true;
        if (frame.raw.width != w || frame.raw.height != h)
          throw InputError(what + ": embedded PNG is " + std::to_string(frame.raw.width) + "x" +
                           std::to_string(frame.raw.height) + " but the raw record says " + std::to_string(w) + "x" +
                           std::to_string(h));
      } else {
        const std::size_t n = std::size_t(w) * std::size_t(h);
        r.need(32, n * 2, "raw image pixels");
        frame.raw.width = w;
        frame.raw.height = h;
        frame.raw.counts.resize(n);
        for (std::size_t k = 0; k < n; ++k) frame.raw.counts[k] = r.u16(32 + 2 * k, "raw pixel");
      }
      have_raw = true;
    } else if (type == kRecordCameraInfo && !frame.has_camera_info) {
      Reader r{rec, len, recordBigEndian(rec, len, what, base + off, "camera info"), &what, base + off};
      r.need(0, kCiMinSize, "camera info record");
      FlirCameraInfo& c = frame.camera;
      c.emissivity = r.f32(kCiEmissivity, "emissivity");
      c.object_distance_m = r.f32(kCiObjectDistance, "object distance");
      c.reflected_temp_k = r.f32(kCiReflectedTemp, "reflected apparent temperature");
      c.atmospheric_temp_k = r.f32(kCiAtmosphericTemp, "atmospheric temperature");
      c.ir_window_temp_k = r.f32(kCiIrWindowTemp, "IR window temperature");
      c.ir_window_transmission = r.f32(kCiIrWindowTrans, "IR window transmission");
      c.relative_humidity = r.f32(kCiHumidity, "relative humidity");
      if (c.relative_humidity > 2) c.relative_humidity /= 100.0;  // some cameras store percent
      c.planck.R1 = r.f32(kCiR1, "Planck R1");
      c.planck.B = r.f32(kCiB, "Planck B");
      c.planck.F = r.f32(kCiF, "Planck F");
      c.planck.O = r.i32(kCiO, "Planck O");
      c.planck.R2 = r.f32(kCiR2, "Planck R2");
      c.atmospheric_trans_alpha1 = r.f32(kCiAlpha1, "atmospheric trans alpha 1");
      c.atmospheric_trans_alpha2 = r.f32(kCiAlpha2, "atmospheric trans alpha 2");
      c.atmospheric_trans_beta1 = r.f32(kCiBeta1, "atmospheric trans beta 1");
      c.atmospheric_trans_beta2 = r.f32(kCiBeta2, "atmospheric trans beta 2");
      c.atmospheric_trans_x = r.f32(kCiX, "atmospheric trans X");
      c.camera_model = r.str(kCiModel, 32, "camera model");
      c.camera_part_number = r.str(kCiPart, 16, "camera part number");
      c.camera_serial_number = r.str(kCiSerial, 16, "camera serial number");
      c.camera_software = r.str(kCiSoftware, 16, "camera software");
      c.raw_value_median = r.u16(kCiRawMedian, "raw value median");
      c.raw_value_range = r.u16(kCiRawRange, "raw value range");
      if (len >= kCiDateTimeEnd) {
        const std::uint32_t secs = r.u32(kCiDateTime, "date/time original (seconds)");
        const std::uint32_t ms = r.u32(kCiDateTime + 4, "date/time original (milliseconds)") & 0xffffu;
        c.timezone_minutes = std::int16_t(r.u16(kCiDateTime + 8, "date/time original (time zone)"));
        if (secs != 0) {
          c.has_datetime = true;
          c.datetime_utc_ns = std::int64_t(secs) * 1000000000 + std::int64_t(ms % 1000) * 1000000;
        }
      }
      if (!(c.planck.R1 > 0) || !(c.planck.B > 0) || !(c.planck.R2 > 0) || !std::isfinite(c.planck.F))
        throw InputError(what + ": camera info at " + hexOffset(base + off) + " has unusable Planck constants R1 " +
                         std::to_string(c.planck.R1) + " B " + std::to_string(c.planck.B) + " R2 " +
                         std::to_string(c.planck.R2));
      if (!(c.emissivity > 0 && c.emissivity <= 1.0001))
        throw InputError(what + ": camera info emissivity " + std::to_string(c.emissivity) + " at " +
                         hexOffset(base + off + kCiEmissivity) + " is not in (0, 1]");
      frame.has_camera_info = true;
    }
  }
  if (!have_raw) throw InputError(what + ": FFF record at " + hexOffset(base) + " has no raw image record (type 1)");
  frame.record_size = end;
  return frame;
}

FlirFrame readFlirFff(const std::string& path) {
  const auto buf = readWholeFile(path);
  return parseFlirFff(buf.data(), buf.size(), path, 0);
}

std::vector<FlirFrame> parseFlirSeq(const std::uint8_t* data, std::size_t size, const std::string& what) {
  std::vector<FlirFrame> frames;
  std::size_t pos = 0;
  static const std::uint8_t kSig[4] = {'F', 'F', 'F', 0};
  while (pos < size) {
    FlirFrame f = parseFlirFff(data + pos, size - pos, what, pos);
    f.raw.index = frames.size();
    const std::size_t next = pos + std::max<std::size_t>(f.record_size, kHeaderSize);
    frames.push_back(std::move(f));
    // Records may be padded: the next one starts at the next signature.
    const std::uint8_t* it = std::search(data + std::min(next, size), data + size, kSig, kSig + 4);
    if (it == data + size) break;
    pos = std::size_t(it - data);
  }
  return frames;
}

std::vector<FlirFrame> readFlirSeq(const std::string& path) {
  const auto buf = readWholeFile(path);
  return parseFlirSeq(buf.data(), buf.size(), path);
}

std::vector<std::uint8_t> encodeFlirFff(const FlirFrame& frame, bool header_big_endian, bool records_big_endian,
                                        FlirRawCoding raw_coding) {
  const ThermalFrame& raw = frame.raw;
  if (raw.width <= 0 || raw.height <= 0 || raw.counts.size() != std::size_t(raw.width) * raw.height)
    throw InputError("encodeFlirFff: inconsistent raw frame");
  std::vector<std::uint8_t> coded;  // the raw image after the record header, unless Raw16
  if (raw_coding == FlirRawCoding::Png) {
    // FLIR stores the PNG's 16-bit samples little-endian (against the PNG rule): swap before encoding.
    std::vector<std::uint16_t> swapped(raw.counts.size());
    for (std::size_t k = 0; k < swapped.size(); ++k)
      swapped[k] = std::uint16_t(raw.counts[k] >> 8 | raw.counts[k] << 8);
    coded = encodePng16(swapped.data(), raw.width, raw.height, 6);
  } else if (raw_coding == FlirRawCoding::JpegLs) {
    std::vector<std::uint16_t> src(raw.counts);
    const charls::frame_info fi{std::uint32_t(raw.width), std::uint32_t(raw.height), 16, 1};
    charls::jpegls_encoder enc;
    enc.frame_info(fi);
    coded.resize(enc.estimated_destination_size());
    enc.destination(coded);
    coded.resize(enc.encode(src));
  }
  const std::uint32_t n_entries = 2;
  const std::size_t dir_off = kHeaderSize;
  const std::size_t raw_off = dir_off + n_entries * kEntrySize;
  const std::size_t raw_len = 32 + (raw_coding == FlirRawCoding::Raw16 ? raw.counts.size() * 2 : coded.size());
  const std::size_t ci_off = raw_off + raw_len;
  const std::size_t ci_len = 0x400;
  std::vector<std::uint8_t> out(ci_off + ci_len, 0);
  std::memcpy(out.data(), "FFF\0", 4);
  std::memcpy(out.data() + 4, "ThermoMap", 9);
  Writer h{out, header_big_endian};
  h.u32(20, 100);
  h.u32(24, std::uint32_t(dir_off));
  h.u32(28, n_entries);
  auto entry = [&](std::size_t i, std::uint16_t type, std::size_t off, std::size_t len) {
    const std::size_t e = dir_off + i * kEntrySize;
    h.u16(e, type);
    h.u16(e + 2, 1);
    h.u32(e + 4, 100);
    h.u32(e + 8, 1);
    h.u32(e + 12, std::uint32_t(off));
    h.u32(e + 16, std::uint32_t(len));
  };
  entry(0, kRecordRawData, raw_off, raw_len);
  entry(1, kRecordCameraInfo, ci_off, ci_len);
  Writer r{out, records_big_endian};
  r.u16(raw_off, 2);
  r.u16(raw_off + 2, std::uint16_t(raw.width));
  r.u16(raw_off + 4, std::uint16_t(raw.height));
  if (raw_coding == FlirRawCoding::Raw16) {
    for (std::size_t k = 0; k < raw.counts.size(); ++k) r.u16(raw_off + 32 + 2 * k, raw.counts[k]);
  } else {
    std::memcpy(out.data() + raw_off + 32, coded.data(), coded.size());
  }
  const FlirCameraInfo& c = frame.camera;
  r.u16(ci_off, 2);
  r.f32(ci_off + kCiEmissivity, c.emissivity);
  r.f32(ci_off + kCiObjectDistance, c.object_distance_m);
  r.f32(ci_off + kCiReflectedTemp, c.reflected_temp_k);
  r.f32(ci_off + kCiAtmosphericTemp, c.atmospheric_temp_k);
  r.f32(ci_off + kCiIrWindowTemp, c.ir_window_temp_k);
  r.f32(ci_off + kCiIrWindowTrans, c.ir_window_transmission);
  r.f32(ci_off + kCiHumidity, c.relative_humidity);
  r.f32(ci_off + kCiR1, c.planck.R1);
  r.f32(ci_off + kCiB, c.planck.B);
  r.f32(ci_off + kCiF, c.planck.F);
  r.u32(ci_off + kCiO, std::uint32_t(std::int32_t(std::lround(c.planck.O))));
  r.f32(ci_off + kCiR2, c.planck.R2);
  r.f32(ci_off + kCiAlpha1, c.atmospheric_trans_alpha1);
  r.f32(ci_off + kCiAlpha2, c.atmospheric_trans_alpha2);
  r.f32(ci_off + kCiBeta1, c.atmospheric_trans_beta1);
  r.f32(ci_off + kCiBeta2, c.atmospheric_trans_beta2);
  r.f32(ci_off + kCiX, c.atmospheric_trans_x);
  r.str(ci_off + kCiModel, 32, c.camera_model);
  r.str(ci_off + kCiPart, 16, c.camera_part_number);
  r.str(ci_off + kCiSerial, 16, c.camera_serial_number);
  r.str(ci_off + kCiSoftware, 16, c.camera_software);
  r.u16(ci_off + kCiRawMedian, std::uint16_t(c.raw_value_median));
  r.u16(ci_off + kCiRawRange, std::uint16_t(c.raw_value_range));
  if (c.has_datetime) {
    r.u32(ci_off + kCiDateTime, std::uint32_t(c.datetime_utc_ns / 1000000000));
    r.u32(ci_off + kCiDateTime + 4, std::uint32_t((c.datetime_utc_ns / 1000000) % 1000));
    r.u16(ci_off + kCiDateTime + 8, std::uint16_t(std::int16_t(c.timezone_minutes)));
  }
  return out;
}

}  // namespace thermomap
