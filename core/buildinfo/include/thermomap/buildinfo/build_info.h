#pragma once
// What this build is: the version, the git revision it was built from, and the versions of the libraries it
// was built against. Used by `--version` of both programs and by the GUI's About dialog. No heavy header
// here: the libraries' version headers are included in the .cpp files only.
#include <string>
#include <utility>
#include <vector>

namespace thermomap {

const char* versionString();  // the project version, e.g. "0.1.0"
// The git revision of the source tree at build time: 12 hex digits, with "-modified" when the tree had
// uncommitted changes; "unknown" when the source is not a git checkout (a release tarball).
const char* gitRevision();
// "PROGRAM 0.1.0 (git 0123456789ab)": the first line of --version.
std::string versionLine(const std::string& program);
// (library, version) of the libraries the engine was built against: VTK, PCL, OpenCV, Ceres, Embree,
// Aravis, Eigen, libpcap, SQLite (the GUI adds Qt).
std::vector<std::pair<std::string, std::string>> libraryVersions();

}  // namespace thermomap
