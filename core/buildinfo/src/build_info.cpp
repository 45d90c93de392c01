#include "thermomap/buildinfo/build_info.h"

#include "thermomap_git_revision.h"  // generated at build time by cmake/git_revision.cmake

namespace thermomap {

const char* versionString() { return THERMOMAP_BUILD_VERSION; }
const char* gitRevision() { return THERMOMAP_GIT_REVISION; }

std::string versionLine(const std::string& program) {
  return program + " " + versionString() + " (git " + gitRevision() + ")";
}

}  // namespace thermomap
