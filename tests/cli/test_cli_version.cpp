// --version of both programs names the version and the git revision of the source they were built from; the
// man pages are generated from the programs' own --help: every subcommand and its options are in them, and
// man renders them without warnings.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <regex>
#include <string>

namespace {

std::string run(const std::string& cmd) {
  std::unique_ptr<FILE, int (*)(FILE*)> p(popen((cmd + " 2>&1").c_str(), "r"), pclose);
  std::string out;
  char buf[4096];
  std::size_t n;
  while (p && (n = fread(buf, 1, sizeof buf, p.get())) > 0) out.append(buf, n);
  return out;
}

std::string firstLine(const std::string& s) { return s.substr(0, s.find('\n')); }

// The revision as git says it, or "unknown" outside a checkout (a tarball build).
std::string expectedRevision() {
  if (!std::filesystem::exists(std::string(THERMOMAP_SOURCE_DIR) + "/.git")) return "unknown";
  std::string rev = run("git -C '" + std::string(THERMOMAP_SOURCE_DIR) + "' rev-parse --short=12 HEAD");
  while (!rev.empty() && (rev.back() == '\n' || rev.back() == '\r')) rev.pop_back();
  return rev;
}

}  // namespace

TEST(Version, CliNamesVersionRevisionAndLibraries) {
  const std::string out = run(std::string(THERMOMAP_CLI) + " --version");
  const std::regex line(R"(thermomap-cli (\d+\.\d+\.\d+) \(git ([0-9a-f]{12}(-modified)?|unknown)\))");
  std::smatch m;
  const std::string first = firstLine(out);
  ASSERT_TRUE(std::regex_match(first, m, line)) << out;
  EXPECT_EQ(m[1].str(), THERMOMAP_PROJECT_VERSION);
  const std::string rev = m[2].str();
  EXPECT_EQ(rev.substr(0, rev.find('-')), expectedRevision()) << "the binary is stale: rebuild";
  for (const char* lib : {"VTK 9", "PCL 1.", "OpenCV 4", "Ceres 2", "Embree 3", "Aravis 0.8", "Eigen 3"})
    EXPECT_NE(out.find(std::string("\n  ") + lib), std::string::npos) << lib << " missing in\n" << out;
}

TEST(Version, GuiNamesVersionAndRevision) {
  const std::string out = run("QT_QPA_PLATFORM=offscreen " + std::string(THERMOMAP_GUI) + " --version");
  EXPECT_NE(out.find(std::string("ThermoMap ") + THERMOMAP_PROJECT_VERSION + " (git " + expectedRevision()),
            std::string::npos)
      << out;
}

TEST(ManPages, EverySubcommandAndItsOptionsRenderWithoutWarnings) {
  const std::string man = std::string(THERMOMAP_BINARY_DIR) + "/man/";
  ASSERT_TRUE(std::filesystem::exists(man + "thermomap-cli.1"));
  ASSERT_TRUE(std::filesystem::exists(man + "thermomap.1"));
  const std::string page = run("MANWIDTH=100 man --warnings -l " + man + "thermomap-cli.1");
  EXPECT_EQ(page.find("warning"), std::string::npos) << page.substr(0, 2000);
  // Every subcommand --help lists, in the COMMANDS section with its own usage line.
  const std::string help = run(std::string(THERMOMAP_CLI) + " --help");
  const auto subs = help.substr(help.find("Subcommands:"));
  std::regex sub_re(R"(\n  ([a-z][a-z0-9-]*)  )");
  int n = 0;
  for (auto it = std::sregex_iterator(subs.begin(), subs.end(), sub_re); it != std::sregex_iterator(); ++it, ++n) {
    const std::string name = (*it)[1].str();
    EXPECT_NE(page.find("Usage: thermomap-cli " + name), std::string::npos) << name << " missing from the man page";
  }
  EXPECT_GE(n, 12);
  EXPECT_NE(page.find("Usage: thermomap-cli calibrate intrinsics"), std::string::npos);
  EXPECT_NE(page.find("--frame-rate"), std::string::npos);  // a subcommand's option
  EXPECT_NE(page.find("EXIT STATUS"), std::string::npos);
  const std::string gui = run("MANWIDTH=100 man --warnings -l " + man + "thermomap.1");
  EXPECT_NE(gui.find("--screenshot"), std::string::npos) << gui;
  EXPECT_EQ(gui.find("warning"), std::string::npos) << gui;
}
