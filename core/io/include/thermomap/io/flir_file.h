#pragma once
// The FLIR files thermographers already have, behind one entry point:
//   .fff  one FFF record (a single radiometric frame);
//   .seq  FFF records one after another (a radiometric sequence, raw uint16 or PNG raw images);
//   .csq  FFF records whose raw images are JPEG-LS streams (FLIR's compressed sequence);
//   .jpg  a radiometric JPEG from a FLIR handheld or drone camera: an ordinary JPEG whose APP1 segments
//         tagged "FLIR" carry one FFF record (usually with a byte-swapped PNG raw image) in pieces.
// The kind is taken from the bytes, never from the file name. Every error names the file and the offset or
// segment that is wrong.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "thermomap/io/flir_fff.h"

namespace thermomap {

enum class FlirFileKind { None, Fff, Seq, Csq, RadiometricJpeg };
const char* flirFileKindName(FlirFileKind k);  // "fff", "seq", "csq", "radiometric-jpeg", "none"

// Whether a file is a FLIR file, from its first bytes: Fff for any file that starts with an FFF record
// (readFlirFile tells .fff, .seq and .csq apart), RadiometricJpeg for a JPEG with a FLIR APP1 segment, None
// for anything else, including unreadable files (readFlirFile then says why).
FlirFileKind sniffFlirFile(const std::string& path);

struct FlirRecording {
  std::string path;
  FlirFileKind kind = FlirFileKind::None;
  std::vector<FlirFrame> frames;  // file order; raw.index = position, raw.stamp_ns = camera time when known
  bool has_times = false;         // every frame has the camera's Date/Time Original
};

// Reads every frame. Throws InputError naming the file and the offset or segment on a foreign, truncated or
// corrupt file. Frame stamps: the camera's date/time (UTC ns) when every frame has one, else 0.
FlirRecording readFlirFile(const std::string& path);
// The same from memory; `what` names the source in errors.
FlirRecording parseFlirBytes(const std::uint8_t* data, std::size_t size, const std::string& what);

// The FFF record carried by a radiometric JPEG's FLIR APP1 segments, reassembled in segment order.
std::vector<std::uint8_t> extractFlirFffFromJpeg(const std::uint8_t* data, std::size_t size, const std::string& what);

// Inserts `fff` into a JPEG (right after SOI) as FLIR APP1 segments of at most `max_piece` bytes each, the
// way FLIR cameras write them; used by tests and by anyone making a radiometric JPEG from a frame.
std::vector<std::uint8_t> insertFlirSegments(const std::vector<std::uint8_t>& jpeg, const std::vector<std::uint8_t>& fff,
                                             std::size_t max_piece = 65000);

}  // namespace thermomap
