#include "thermomap/buildinfo/resources.h"

#include <unistd.h>

#include <filesystem>

namespace thermomap {
namespace fs = std::filesystem;

std::vector<std::string> resourceDirCandidates() {
  std::vector<std::string> c;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec && !exe.empty()) c.push_back((exe.parent_path().parent_path() / "share/thermomap/resources").lexically_normal().string());
#ifdef THERMOMAP_SOURCE_RESOURCE_DIR
  c.push_back(THERMOMAP_SOURCE_RESOURCE_DIR);
#endif
  c.push_back("/usr/share/thermomap/resources");
  return c;
}

std::string findResource(const std::string& relative) {
  std::error_code ec;
  for (const auto& d : resourceDirCandidates())
    if (fs::exists(fs::path(d) / relative, ec)) return (fs::path(d) / relative).string();
  return {};
}

std::string resourceDir(const std::string& relative) {
  std::error_code ec;
  const auto c = resourceDirCandidates();
  for (const auto& d : c)
    if (fs::exists(fs::path(d) / relative, ec)) return d;
  return c.front();
}

}  // namespace thermomap
