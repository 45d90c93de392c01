// Velodyne position packets (port 8308): top-of-hour time, PPS status and the GPS receiver's NMEA $GPRMC
// sentence, at the offsets of the VLP-16 / VLP-32C / HDL-32E manuals.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "thermomap/io/velodyne.h"

namespace thermomap {

namespace {

constexpr std::size_t kTimestampOffset = 198;  // uint32 LE, microseconds past the hour
constexpr std::size_t kPpsOffset = 202;
constexpr std::size_t kNmeaOffset = 206;
constexpr std::size_t kNmeaMaxBytes = 128;

std::vector<std::string> splitFields(const std::string& s) {
  std::vector<std::string> f;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = s.find(',', start);
    if (comma == std::string::npos) {
      f.push_back(s.substr(start));
      return f;
    }
    f.push_back(s.substr(start, comma - start));
    start = comma + 1;
  }
}

bool allDigitsOrDot(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!((c >= '0' && c <= '9') || c == '.')) return false;
  return true;
}

bool toDouble(const std::string& s, double& v) {
  if (!allDigitsOrDot(s)) return false;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end && *end == '\0';
}

// NMEA ddmm.mmmm / dddmm.mmmm into degrees.
bool nmeaAngle(const std::string& s, int degree_digits, double& deg) {
  if (s.size() < std::size_t(degree_digits + 2) || !allDigitsOrDot(s)) return false;
  double d = 0, m = 0;
  if (!toDouble(s.substr(0, degree_digits), d) || !toDouble(s.substr(degree_digits), m)) return false;
  if (m >= 60.0) return false;
  deg = d + m / 60.0;
  return true;
}

int hexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

}  // namespace

bool parseGprmc(const std::string& sentence, PositionPacket& pp) {
  pp.valid = false;
  pp.checksum_ok = false;
  // $xxRMC with any talker (GP, GN, GL).
  if (sentence.size() < 7 || sentence[0] != '$' || sentence.compare(3, 4, "RMC,") != 0) {
    pp.error = "not an RMC sentence: '" + sentence.substr(0, 16) + "'";
    return false;
  }
  std::string body = sentence.substr(1);
  const std::size_t star = body.find('*');
  if (star != std::string::npos) {
    unsigned sum = 0;
    for (std::size_t i = 0; i < star; ++i) sum ^= static_cast<unsigned char>(body[i]);
    const int h = star + 1 < body.size() ? hexDigit(body[star + 1]) : -1;
    const int l = star + 2 < body.size() ? hexDigit(body[star + 2]) : -1;
    if (h < 0 || l < 0) {
      pp.error = "RMC checksum after '*' is not two hex digits";
      return false;
    }
    if (unsigned(h * 16 + l) != sum) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "RMC checksum mismatch: sentence says %X%X, computed %02X", h, l, sum);
      pp.error = buf;
      return false;
    }
    pp.checksum_ok = true;
    body.resize(star);
  }
  const std::vector<std::string> f = splitFields(body);
  // RMC,time,status,lat,N,lon,E,speed,course,date[,magvar,E[,mode]]
  if (f.size() < 10) {
    pp.error = "RMC sentence has " + std::to_string(f.size()) + " fields, expected at least 10";
    return false;
  }
  const std::string& time = f[1];
  if (!time.empty()) {
    double hh = 0, mm = 0, ss = 0;
    if (time.size() < 6 || !toDouble(time.substr(0, 2), hh) || !toDouble(time.substr(2, 2), mm) ||
        !toDouble(time.substr(4), ss) || hh >= 24 || mm >= 60 || ss >= 61) {
      pp.error = "RMC time field '" + time + "' is not hhmmss.ss";
      return false;
    }
    pp.utc_hour = int(hh);
    pp.utc_minute = int(mm);
    pp.utc_second = ss;
  }
  if (f[2] != "A" && f[2] != "V") {
    pp.error = "RMC status field '" + f[2] + "' is neither A nor V";
    return false;
  }
  pp.fix_valid = f[2] == "A";
  if (!f[3].empty()) {
    if (!nmeaAngle(f[3], 2, pp.latitude_deg) || pp.latitude_deg > 90 || (f[4] != "N" && f[4] != "S")) {
      pp.error = "RMC latitude '" + f[3] + "," + f[4] + "' is not ddmm.mmmm,N|S";
      return false;
    }
    if (f[4] == "S") pp.latitude_deg = -pp.latitude_deg;
  }
  if (!f[5].empty()) {
    if (!nmeaAngle(f[5], 3, pp.longitude_deg) || pp.longitude_deg > 180 || (f[6] != "E" && f[6] != "W")) {
      pp.error = "RMC longitude '" + f[5] + "," + f[6] + "' is not dddmm.mmmm,E|W";
      return false;
    }
    if (f[6] == "W") pp.longitude_deg = -pp.longitude_deg;
  }
  if (!f[7].empty() && !toDouble(f[7], pp.speed_knots)) {
    pp.error = "RMC speed '" + f[7] + "' is not a number";
    return false;
  }
  if (!f[8].empty() && !toDouble(f[8], pp.course_deg)) {
    pp.error = "RMC course '" + f[8] + "' is not a number";
    return false;
  }
  const std::string& date = f[9];
  if (!date.empty()) {
    double dd = 0, mo = 0, yy = 0;
    if (date.size() != 6 || !toDouble(date.substr(0, 2), dd) || !toDouble(date.substr(2, 2), mo) ||
        !toDouble(date.substr(4, 2), yy) || dd < 1 || dd > 31 || mo < 1 || mo > 12) {
      pp.error = "RMC date field '" + date + "' is not ddmmyy";
      return false;
    }
    pp.day = int(dd);
    pp.month = int(mo);
    pp.year = 2000 + int(yy);
  }
  if (pp.fix_valid && (f[3].empty() || f[5].empty())) {
    pp.error = "RMC says the fix is valid (A) but has no position";
    return false;
  }
  pp.error.clear();
  pp.valid = true;
  return true;
}

PositionPacket parsePositionPacket(const std::uint8_t* payload, std::size_t size) {
  PositionPacket pp;
  if (payload == nullptr || size != kVelodynePositionPacketSize) {
    pp.error = "position packet payload is " + std::to_string(size) + " bytes, expected " +
               std::to_string(kVelodynePositionPacketSize);
    return pp;
  }
  pp.top_of_hour_us = std::uint32_t(payload[kTimestampOffset]) | (std::uint32_t(payload[kTimestampOffset + 1]) << 8) |
                      (std::uint32_t(payload[kTimestampOffset + 2]) << 16) |
                      (std::uint32_t(payload[kTimestampOffset + 3]) << 24);
  pp.pps_status = payload[kPpsOffset];
  static const char* const kPps[] = {"absent", "synchronizing", "locked", "error"};
  pp.pps_status_text = pp.pps_status < 4 ? kPps[pp.pps_status] : "invalid";

  const char* nmea = reinterpret_cast<const char*>(payload + kNmeaOffset);
  std::size_t n = 0;
  while (n < kNmeaMaxBytes && nmea[n] != '\0') ++n;
  std::string s(nmea, n);
  while (!s.empty() && (s.back() == '\r' || s.back() == '\n' || s.back() == ' ')) s.pop_back();
  pp.nmea = s;
  if (s.empty()) {
    pp.error = "no NMEA sentence at byte 206 (no GPS receiver connected)";
    return pp;
  }
  parseGprmc(s, pp);
  return pp;
}

}  // namespace thermomap
