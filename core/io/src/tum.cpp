// TUM RGB-D trajectory files: one pose per line, "timestamp tx ty tz qx qy qz qw", '#' comments.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "thermomap/io/session.h"

namespace thermomap {

std::vector<TumPose> readTum(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw InputError(path + ": cannot open TUM trajectory: " + std::strerror(errno));
  std::vector<TumPose> poses;
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(f, line)) {
    ++line_no;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream in(line);
    in.imbue(std::locale::classic());
    double v[8];
    int n = 0;
    std::string tok;
    while (in >> tok) {
      if (n >= 8) {
        n = 9;
        break;
      }
      char* end = nullptr;
      errno = 0;
      v[n] = std::strtod(tok.c_str(), &end);
      if (end == tok.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(v[n]))
        throw InputError(path + ": line " + std::to_string(line_no) + ": field " + std::to_string(n + 1) +
                         " '" + tok + "' is not a number");
      ++n;
    }
    if (n != 8)
      throw InputError(path + ": line " + std::to_string(line_no) +
                       ": expected 8 numbers (timestamp tx ty tz qx qy qz qw), found " +
                       (n > 8 ? std::string("more") : std::to_string(n)));
    TumPose p{v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7]};
    const double norm = std::sqrt(p.qx * p.qx + p.qy * p.qy + p.qz * p.qz + p.qw * p.qw);
    if (std::abs(norm - 1.0) > 1e-2)
      throw InputError(path + ": line " + std::to_string(line_no) + ": quaternion norm " + std::to_string(norm) +
                       " is not 1 (expected qx qy qz qw of a rotation)");
    p.qx /= norm, p.qy /= norm, p.qz /= norm, p.qw /= norm;
    poses.push_back(p);
  }
  if (f.bad()) throw InputError(path + ": read error");
  return poses;
}

void writeTum(const std::string& path, const std::vector<TumPose>& poses) {
  std::FILE* fp = std::fopen(path.c_str(), "w");
  if (!fp) throw InputError(path + ": cannot create TUM trajectory: " + std::strerror(errno));
  std::fprintf(fp, "# timestamp tx ty tz qx qy qz qw\n");
  for (const TumPose& p : poses)
    std::fprintf(fp, "%.9f %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", p.stamp_s, p.tx, p.ty, p.tz, p.qx, p.qy,
                 p.qz, p.qw);
  const bool ok = std::fflush(fp) == 0 && !std::ferror(fp);
  std::fclose(fp);
  if (!ok) throw InputError(path + ": writing TUM trajectory failed");
}

}  // namespace thermomap
