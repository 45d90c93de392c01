#include <algorithm>
#include <iostream>
#include <utility>
#include <vector>

#include "commands.h"
#include "thermomap/buildinfo/build_info.h"
#include "thermomap/buildinfo/resources.h"
#include "thermomap/io/types.h"

namespace thermomap::cli {

int g_exit_code = kOk;

namespace {
std::vector<std::pair<int, AddCommandFn>>& registry() {
  static std::vector<std::pair<int, AddCommandFn>> r;
  return r;
}
}  // namespace

CommandRegistrar::CommandRegistrar(int order, AddCommandFn add) { registry().emplace_back(order, std::move(add)); }

void guarded(const std::string& command, const std::function<int()>& fn) {
  try {
    g_exit_code = fn();
  } catch (const InputError& e) {
    std::cerr << "thermomap-cli " << command << ": " << e.what() << "\n";
    g_exit_code = kBadInput;
  } catch (const std::exception& e) {
    std::cerr << "thermomap-cli " << command << ": error: " << e.what() << "\n";
    g_exit_code = kFailed;
  }
}

}  // namespace thermomap::cli

int main(int argc, char** argv) {
  using namespace thermomap::cli;
  CLI::App app{"ThermoMap: thermal-infrared + LiDAR SLAM and 3D thermographic mapping", "thermomap-cli"};
  // The version and the git revision, then the libraries built against (one per line).
  app.set_version_flag("--version", [] {
    std::string v = thermomap::versionLine("thermomap-cli");
    for (const auto& [lib, ver] : thermomap::libraryVersions()) v += "\n  " + lib + " " + ver;
    v += "\nresources: " + thermomap::resourceDir("scenes");  // the installed package's, or the source tree's
    return v;
  });
  app.require_subcommand(1);

  auto& cmds = registry();
  std::stable_sort(cmds.begin(), cmds.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& c : cmds) c.second(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kUsage;
  }
  return g_exit_code;
}
