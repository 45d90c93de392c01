// FLIR .fff / .seq / .csq / radiometric JPEG: sniffing, APP1 reassembly, and one reader (see flir_file.h).
// The APP1 layout follows ExifTool's FLIR module: payload "FLIR\0", a format byte (1), the piece index, the
// index of the last piece, then that piece of the FFF record.
#include "thermomap/io/flir_file.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

namespace thermomap {
namespace {

constexpr std::uint8_t kFlirTag[5] = {'F', 'L', 'I', 'R', 0};
constexpr std::size_t kPieceHeader = 8;  // "FLIR\0", format, index, last index

std::string at(std::size_t off) {
  std::ostringstream s;
  s << "offset " << off << " (0x" << std::hex << off << ")";
  return s.str();
}

std::vector<std::uint8_t> readAll(const std::string& path, std::size_t limit = SIZE_MAX) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot open: " + std::strerror(errno));
  std::vector<std::uint8_t> buf;
  if (limit == SIZE_MAX) {
    buf.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  } else {
    buf.resize(limit);
    f.read(reinterpret_cast<char*>(buf.data()), std::streamsize(limit));
    buf.resize(std::size_t(f.gcount()));
  }
  if (f.bad()) throw InputError(path + ": read error");
  return buf;
}

bool isFffStart(const std::uint8_t* p, std::size_t n) {
  return n >= 4 && (std::memcmp(p, "FFF\0", 4) == 0 || std::memcmp(p, "AFF\0", 4) == 0);
}

bool isJpeg(const std::uint8_t* p, std::size_t n) { return n >= 3 && p[0] == 0xff && p[1] == 0xd8 && p[2] == 0xff; }

// Walks the JPEG's marker segments up to the start of scan; calls fn(payload offset, payload length) for
// each APP1 segment. Throws on a segment that runs past the end.
template <class Fn>
void forEachApp1(const std::uint8_t* d, std::size_t n, const std::string& what, Fn fn) {
  std::size_t pos = 2;
  while (pos + 4 <= n) {
    if (d[pos] != 0xff)
      throw InputError(what + ": expected a JPEG marker (0xFF) at " + at(pos) + ", found 0x" + [&] {
        std::ostringstream s;
        s << std::hex << int(d[pos]);
        return s.str();
      }());
    const std::uint8_t marker = d[pos + 1];
    if (marker == 0xff) { ++pos; continue; }  // fill byte
    if (marker == 0xd9 || marker == 0xda) return;  // EOI or start of scan: no metadata after this
    if (marker == 0x01 || (marker >= 0xd0 && marker <= 0xd7)) { pos += 2; continue; }  // no length
    const std::size_t len = std::size_t(d[pos + 2]) << 8 | d[pos + 3];
    if (len < 2 || pos + 2 + len > n)
      throw InputError(what + ": JPEG segment 0xFF" + [&] {
        std::ostringstream s;
        s << std::uppercase << std::hex << int(marker);
        return s.str();
      }() + " at " + at(pos) + " declares " + std::to_string(len) + " bytes but the file ends after " +
                       std::to_string(n - pos - 2));
    if (marker == 0xe1) fn(pos + 4, len - 2);
    pos += 2 + len;
  }
}

}  // namespace

const char* flirFileKindName(FlirFileKind k) {
  switch (k) {
    case FlirFileKind::Fff: return "fff";
    case FlirFileKind::Seq: return "seq";
    case FlirFileKind::Csq: return "csq";
    case FlirFileKind::RadiometricJpeg: return "radiometric-jpeg";
    case FlirFileKind::None: break;
  }
  return "none";
}

std::vector<std::uint8_t> extractFlirFffFromJpeg(const std::uint8_t* d, std::size_t n, const std::string& what) {
  if (!isJpeg(d, n)) throw InputError(what + ": not a JPEG (no SOI marker FF D8 FF at offset 0)");
  std::map<int, std::pair<std::size_t, std::size_t>> pieces;  // index -> (offset, length)
  int last = -1;
  forEachApp1(d, n, what, [&](std::size_t off, std::size_t len) {
    if (len < kPieceHeader || std::memcmp(d + off, kFlirTag, 5) != 0) return;  // EXIF, XMP, ...
    const int index = d[off + 6], last_index = d[off + 7];
    if (last >= 0 && last_index != last)
      throw InputError(what + ": FLIR APP1 segment at " + at(off - 4) + " says the last piece is " +
                       std::to_string(last_index) + ", an earlier one said " + std::to_string(last));
    last = last_index;
    if (index > last_index)
      throw InputError(what + ": FLIR APP1 segment at " + at(off - 4) + " is piece " + std::to_string(index) +
                       " of pieces 0.." + std::to_string(last_index));
    if (!pieces.emplace(index, std::make_pair(off + kPieceHeader, len - kPieceHeader)).second)
      throw InputError(what + ": FLIR APP1 piece " + std::to_string(index) + " appears twice (again at " +
                       at(off - 4) + ")");
  });
  if (last < 0)
    throw InputError(what + ": a JPEG without FLIR APP1 segments (not a radiometric JPEG: it holds no temperatures)");
  std::vector<std::uint8_t> fff;
  for (int i = 0; i <= last; ++i) {
    auto it = pieces.find(i);
    if (it == pieces.end())
      throw InputError(what + ": FLIR APP1 piece " + std::to_string(i) + " of pieces 0.." + std::to_string(last) +
                       " is missing (the file was cut or edited by a tool that dropped metadata)");
    fff.insert(fff.end(), d + it->second.first, d + it->second.first + it->second.second);
  }
  return fff;
}

std::vector<std::uint8_t> insertFlirSegments(const std::vector<std::uint8_t>& jpeg, const std::vector<std::uint8_t>& fff,
                                             std::size_t max_piece) {
  if (!isJpeg(jpeg.data(), jpeg.size())) throw InputError("insertFlirSegments: the base image is not a JPEG");
  max_piece = std::min<std::size_t>(max_piece, 65533 - kPieceHeader);
  const std::size_t count = std::max<std::size_t>(1, (fff.size() + max_piece - 1) / max_piece);
  if (count > 256) throw InputError("insertFlirSegments: FFF record too large for 256 APP1 pieces");
  std::vector<std::uint8_t> out(jpeg.begin(), jpeg.begin() + 2);  // SOI
  for (std::size_t i = 0; i < count; ++i) {
    const std::size_t b = i * max_piece, e = std::min(fff.size(), b + max_piece);
    const std::size_t len = 2 + kPieceHeader + (e - b);
    const std::uint8_t hdr[4] = {0xff, 0xe1, std::uint8_t(len >> 8), std::uint8_t(len)};
    out.insert(out.end(), hdr, hdr + 4);
    out.insert(out.end(), kFlirTag, kFlirTag + 5);
    out.push_back(1);
    out.push_back(std::uint8_t(i));
    out.push_back(std::uint8_t(count - 1));
    out.insert(out.end(), fff.begin() + std::ptrdiff_t(b), fff.begin() + std::ptrdiff_t(e));
  }
  out.insert(out.end(), jpeg.begin() + 2, jpeg.end());
  return out;
}

FlirFileKind sniffFlirFile(const std::string& path) {
  std::vector<std::uint8_t> head;
  try {
    head = readAll(path, 4);
  } catch (const InputError&) {
    return FlirFileKind::None;
  }
  // FFF records: one (.fff), several (.seq) or JPEG-LS coded (.csq); readFlirFile tells them apart.
  if (isFffStart(head.data(), head.size())) return FlirFileKind::Fff;
  if (isJpeg(head.data(), head.size())) {
    try {
      const auto buf = readAll(path);
      bool flir = false;
      forEachApp1(buf.data(), buf.size(), path, [&](std::size_t off, std::size_t len) {
        if (len >= kPieceHeader && std::memcmp(buf.data() + off, kFlirTag, 5) == 0) flir = true;
      });
      return flir ? FlirFileKind::RadiometricJpeg : FlirFileKind::None;
    } catch (const InputError&) {
      return FlirFileKind::None;
    }
  }
  return FlirFileKind::None;
}

FlirRecording parseFlirBytes(const std::uint8_t* data, std::size_t size, const std::string& what) {
  if (size == 0) throw InputError(what + ": empty file (expected a FLIR .fff, .seq, .csq or radiometric JPEG)");
  FlirRecording rec;
  rec.path = what;
  if (isJpeg(data, size)) {
    const auto fff = extractFlirFffFromJpeg(data, size, what);
    rec.frames.push_back(parseFlirFff(fff.data(), fff.size(), what + " (FFF record in the FLIR APP1 segments)", 0));
    rec.kind = FlirFileKind::RadiometricJpeg;
  } else if (isFffStart(data, size)) {
    rec.frames = parseFlirSeq(data, size, what);
    const bool jls = std::any_of(rec.frames.begin(), rec.frames.end(), [](const FlirFrame& f) { return f.raw_was_jpegls; });
    rec.kind = jls ? FlirFileKind::Csq : rec.frames.size() > 1 ? FlirFileKind::Seq : FlirFileKind::Fff;
  } else {
    throw InputError(what + ": not a FLIR file (expected \"FFF\\0\" at offset 0 for .fff/.seq/.csq, or a JPEG "
                     "with FLIR APP1 segments)");
  }
  rec.has_times = !rec.frames.empty() && std::all_of(rec.frames.begin(), rec.frames.end(),
                                                      [](const FlirFrame& f) { return f.camera.has_datetime; });
  for (std::size_t i = 0; i < rec.frames.size(); ++i) {
    rec.frames[i].raw.index = i;
    rec.frames[i].raw.stamp_ns = rec.has_times ? rec.frames[i].camera.datetime_utc_ns : 0;
  }
  return rec;
}

FlirRecording readFlirFile(const std::string& path) {
  const auto buf = readAll(path);
  return parseFlirBytes(buf.data(), buf.size(), path);
}

}  // namespace thermomap
