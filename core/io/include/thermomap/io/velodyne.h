#pragma once
// Velodyne VLP-16 / VLP-32C / HDL-32E packet interpretation. One decoder shared by the offline pcap
// reader, live UDP capture and ROS velodyne_msgs/VelodyneScan decoding, so every source decodes alike.
//
// Data packet (1206-byte UDP payload, port 2368): 12 blocks of {0xFFEE flag, azimuth (0.01 deg),
// 32 x (distance uint16, reflectivity uint8)}, then a 4-byte top-of-hour timestamp (us) and two factory
// bytes (return mode, product id). Position packet (512 bytes, port 8308): top-of-hour timestamp, PPS status
// and an NMEA $GPRMC sentence.
#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "thermomap/io/types.h"

namespace thermomap {

enum class VelodyneModel { Unknown, VLP16, VLP32C, HDL32E };
enum class ReturnMode { Strongest, Last, Dual };

std::string toString(VelodyneModel model);   // "VLP-16", "VLP-32C", "HDL-32E", "unknown"
std::string toString(ReturnMode mode);       // "strongest", "last", "dual"
// Accepts "VLP-16", "vlp16", "VLP32C", "HDL-32E", ... (case and '-' insensitive); nullopt if unknown.
std::optional<VelodyneModel> parseVelodyneModel(const std::string& name);
// Factory byte 0x22 VLP-16, 0x28 VLP-32C, 0x21 HDL-32E; Unknown otherwise.
VelodyneModel modelFromFactoryByte(std::uint8_t product_id);
int laserCount(VelodyneModel model);  // 16 or 32; 0 for Unknown
// Time covered by one data packet (12 blocks; 6 distinct firings in dual mode) and by one firing block:
// VLP-16 1327.104 / 110.592 us, VLP-32C 663.552 / 55.296 us, HDL-32E 552.96 / 46.08 us (single return).
double packetPeriodUs(VelodyneModel model, ReturnMode mode);
double blockPeriodUs(VelodyneModel model);

constexpr std::size_t kVelodyneDataPacketSize = 1206;
constexpr std::size_t kVelodynePositionPacketSize = 512;
constexpr int kVelodyneDataPort = 2368;
constexpr int kVelodynePositionPort = 8308;

// What a data packet says about itself. ok == false: nothing was appended and error says why.
struct PacketInfo {
  VelodyneModel model = VelodyneModel::Unknown;   // the model actually used to decode
  ReturnMode return_mode = ReturnMode::Strongest;
  std::uint8_t factory_return_byte = 0;   // 0x37 strongest, 0x38 last, 0x39 dual
  std::uint8_t factory_product_byte = 0;  // 0x21 HDL-32E, 0x22 VLP-16, 0x28 VLP-32C
  VelodyneModel factory_model = VelodyneModel::Unknown;  // what the factory byte claims
  std::uint32_t top_of_hour_us = 0;
  std::size_t points_emitted = 0;   // returns with a non-zero distance appended to `out`
  std::size_t zero_returns = 0;     // zero-distance (no return) measurements, not emitted
  float first_azimuth_deg = 0;      // block 0 azimuth
  bool ok = false;
  std::string error;
};

class VelodyneDecoder {
 public:
  // Without a forced model the factory product byte chooses the model per packet.
  explicit VelodyneDecoder(std::optional<VelodyneModel> force_model = std::nullopt);

  // Appends the packet's returns to `out`. The manuals stamp a packet with the time of its first firing, so
  // each point's stamp_ns = packet_stamp_ns + its firing offset (the manuals' timing tables). Azimuth is
  // interpolated per firing between consecutive blocks; ring = laser index ordered by elevation (0 lowest).
  // Never throws on bad bytes: returns ok == false with the reason.
  PacketInfo decode(const std::uint8_t* payload, std::size_t size, std::int64_t packet_stamp_ns,
                    std::vector<LidarPoint>& out) const;

  // Header-only look at a packet (size, flags, factory bytes, timestamp); appends nothing.
  PacketInfo inspect(const std::uint8_t* payload, std::size_t size) const;

  const std::optional<VelodyneModel>& forcedModel() const { return force_model_; }

 private:
  std::optional<VelodyneModel> force_model_;
};

// Consistency of a data packet stream with the model named by its factory byte: the azimuth step per
// block pair and the packet rate implied by top-of-hour deltas differ between 16- and 32-laser models.
struct ModelEvidence {
  VelodyneModel factory_model = VelodyneModel::Unknown;
  VelodyneModel timing_model = VelodyneModel::Unknown;  // model implied by azimuth step vs. packet period
  double packet_period_us = 0;      // median top-of-hour delta between consecutive data packets
  double block_azimuth_step_deg = 0;  // median azimuth step between consecutive firing blocks
  double rpm = 0;                   // rotation speed implied by the above
  bool contradiction = false;       // factory byte and timing disagree
  std::string message;              // human-readable explanation when contradiction
};

// Accumulates packet headers and judges which model the timing implies.
class ModelEvidenceCollector {
 public:
  void add(const std::uint8_t* payload, std::size_t size);
  ModelEvidence result() const;
  std::size_t packets() const { return count_; }

 private:
  std::vector<double> period_us_;
  std::vector<double> step_deg_;
  std::vector<std::uint8_t> product_bytes_;
  std::optional<std::uint32_t> last_toh_;
  std::size_t count_ = 0;
  bool dual_ = false;
};

namespace detail {
// Start of one firing (sequence) inside a decoded packet: its azimuth and the index of its first point.
struct FiringMark {
  float azimuth_deg = 0;
  std::size_t begin = 0;
  std::int64_t stamp_ns = 0;
};
}  // namespace detail

// Splits a stream of data packets into rotations at the azimuth wrap (360 -> 0). The first scan may be
// partial (the stream starts mid-rotation); the trailing piece after the last wrap is not a closed scan and
// is only available through flush(). Used by the pcap reader, live capture and VelodyneScan decoding.
class ScanAssembler {
 public:
  explicit ScanAssembler(std::optional<VelodyneModel> force_model = std::nullopt);

  // Decodes one packet; returns its PacketInfo (ok == false: ignored, nothing changes).
  PacketInfo addPacket(const std::uint8_t* payload, std::size_t size, std::int64_t packet_stamp_ns);

  bool hasScan() const { return !ready_.empty(); }
  // Takes the oldest completed scan; false if none.
  bool takeScan(LidarScan& scan);
  std::size_t readyScans() const { return ready_.size(); }
  // The open, not yet closed rotation (points since the last wrap). Returns false if empty.
  bool flush(LidarScan& scan);

  std::size_t closedScans() const { return closed_; }   // scans closed by a wrap so far
  std::size_t pointsInClosedScans() const { return closed_points_; }
  const VelodyneDecoder& decoder() const { return decoder_; }

 private:
  void closeCurrent();

  VelodyneDecoder decoder_;
  LidarScan current_;
  std::deque<LidarScan> ready_;
  bool current_open_ = false;
  std::vector<LidarPoint> scratch_;
  std::vector<detail::FiringMark> marks_;
  std::optional<float> last_azimuth_;
  std::string sensor_;
  std::uint64_t next_index_ = 0;
  std::size_t closed_ = 0;
  std::size_t closed_points_ = 0;
};

// Turns a packet's microseconds-past-the-hour into absolute nanoseconds, given the time the packet was
// captured (pcap record time, or the host receive time for live capture and ROS messages). The hour is the
// one, around the capture time, that puts the sensor time nearest to it; later packets follow the sensor
// clock, with the top-of-hour rollover handled. anchor_to_capture: instead, stamp = capture time of the first
// packet + sensor time elapsed since (sensors without GPS, whose counter runs free).
class TopOfHourClock {
 public:
  explicit TopOfHourClock(bool anchor_to_capture = false) : anchor_to_capture_(anchor_to_capture) {}
  // toh_us must be below 3.6e9 (one hour); callers check it.
  std::int64_t stamp(std::int64_t capture_ns, std::uint32_t toh_us);
  bool anchored() const { return anchored_; }
  // First packet: capture time - sensor time, in seconds.
  double offsetSeconds() const { return offset_s_; }

 private:
  bool anchor_to_capture_;
  bool anchored_ = false;
  std::int64_t base_ns_ = 0;
  std::int64_t last_ns_ = 0;
  double offset_s_ = 0;
};

// Position packet (GPS / PPS). Fields from the NMEA $GPRMC sentence; valid == false when the packet is not a
// position packet or carries no parsable $GPRMC sentence (error says why).
struct PositionPacket {
  bool valid = false;
  std::string error;
  std::uint32_t top_of_hour_us = 0;
  // PPS status byte (offset 202): 0 absent, 1 synchronising, 2 locked, 3 error.
  std::uint8_t pps_status = 0;
  std::string pps_status_text;  // "absent", "synchronizing", "locked", "error"
  std::string nmea;             // the raw sentence, without trailing CR/LF/NUL
  bool checksum_ok = false;     // false also when no checksum is present
  // $GPRMC fields
  int utc_hour = 0, utc_minute = 0;
  double utc_second = 0;
  bool fix_valid = false;       // status 'A' (active) vs 'V' (void)
  double latitude_deg = 0;      // + north
  double longitude_deg = 0;     // + east
  double speed_knots = 0;
  double course_deg = 0;
  int day = 0, month = 0, year = 0;  // year four-digit (2000 + yy)
};

PositionPacket parsePositionPacket(const std::uint8_t* payload, std::size_t size);
// Parses just a $GPRMC sentence into `pp` (used by parsePositionPacket); returns pp.valid.
bool parseGprmc(const std::string& sentence, PositionPacket& pp);

}  // namespace thermomap
