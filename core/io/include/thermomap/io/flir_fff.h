#pragma once
// FLIR FFF radiometric frames and SEQ sequences (a SEQ file is FFF records one after another).
//
// An FFF record: a 64-byte header ("FFF\0", creator, format version 100..199 in the header's byte order,
// offset and count of a directory of 32-byte entries), then the records the directory points at. The
// header may be big- or little-endian, and each record carries its own byte-order mark (a leading uint16
// that reads 2), so a big-endian header can point at little-endian records, as the Duo Pro R writes.
// Read here: the raw image record (type 1: raw uint16 counts, an embedded PNG as radiometric JPEGs carry, or
// a JPEG-LS stream as CSQ files carry) and the camera-info
// record (type 32: Planck constants R1 B F O R2, emissivity, reflected apparent temperature, object
// distance, atmosphere, camera model/serial, the camera's own raw median and range).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "thermomap/geometry/radiometry.h"
#include "thermomap/io/types.h"

namespace thermomap {

struct FlirCameraInfo {
  PlanckConstants planck;            // R1 B F O R2
  double emissivity = 1.0;
  double object_distance_m = 0.0;
  double reflected_temp_k = 293.15;  // reflected apparent temperature
  double atmospheric_temp_k = 293.15;
  double ir_window_temp_k = 293.15;
  double ir_window_transmission = 1.0;
  double relative_humidity = 0.0;    // 0..1
  double atmospheric_trans_alpha1 = 0, atmospheric_trans_alpha2 = 0;
  double atmospheric_trans_beta1 = 0, atmospheric_trans_beta2 = 0, atmospheric_trans_x = 0;
  std::string camera_model, camera_part_number, camera_serial_number, camera_software;
  int raw_value_median = 0;  // as the camera computed it (stored, not recomputed)
  int raw_value_range = 0;
  // Date/Time Original (camera-info 0x384: unix seconds, milliseconds, time-zone minutes west of UTC).
  bool has_datetime = false;
  std::int64_t datetime_utc_ns = 0;  // UTC, nanoseconds since 1970
  int timezone_minutes = 0;          // local = UTC - timezone_minutes (FLIR's sign)
};

// How encodeFlirFff stores the raw image (the three codings real FLIR files use).
enum class FlirRawCoding { Raw16, Png, JpegLs };

struct FlirFrame {
  ThermalFrame raw;              // raw radiometric counts, row-major
  FlirCameraInfo camera;
  bool has_camera_info = false;
  bool header_big_endian = true;       // byte order of the FFF header / directory
  bool raw_big_endian = false;         // byte order of the raw image record
  bool raw_was_png = false;            // raw record held an embedded PNG
  bool raw_was_jpegls = false;         // raw record held a JPEG-LS stream (CSQ)
  std::size_t record_offset = 0;       // where this FFF record starts in its file
  std::size_t record_size = 0;         // bytes spanned by this record (header + directory + records)

  // Planck-mode radiometry with this camera's constants, emissivity and reflected temperature.
  Radiometry radiometry() const;
};

// One FFF record from memory; `what` names the source in errors (file name and offset are added).
FlirFrame parseFlirFff(const std::uint8_t* data, std::size_t size, const std::string& what,
                       std::size_t base_offset = 0);
// A .fff file (the first record; a file with several records is a SEQ: use readFlirSeq).
FlirFrame readFlirFff(const std::string& path);
// All records of a .seq file (or a single .fff), in file order.
std::vector<FlirFrame> readFlirSeq(const std::string& path);
// The same from memory.
std::vector<FlirFrame> parseFlirSeq(const std::uint8_t* data, std::size_t size, const std::string& what);

// Encodes an FFF record (raw image + camera info) in the requested byte orders; used by tests and the
// simulator. Round-trips through parseFlirFff.
std::vector<std::uint8_t> encodeFlirFff(const FlirFrame& frame, bool header_big_endian, bool records_big_endian,
                                        FlirRawCoding raw_coding = FlirRawCoding::Raw16);

}  // namespace thermomap
