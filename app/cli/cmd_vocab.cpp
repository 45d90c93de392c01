// thermomap-cli vocab train --images DIR|--session DIR... --out FILE: trains the bag-of-binary-words vocabulary
// used by loop closing (ORB on the fixed-range 8-bit thermal image, k-majority tree, TF-IDF).
// thermomap-cli vocab info FILE: size, words, load time.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <random>

#include "commands.h"
#include "thermomap/io/flir_fff.h"
#include "thermomap/io/session.h"
#include "thermomap/io/thermal_image.h"
#include "thermomap/loop/thermal_orb.h"
#include "thermomap/loop/vocabulary.h"

namespace thermomap::cli {
namespace {

namespace fs = std::filesystem;

struct VocabArgs {
  std::vector<std::string> images, sessions;
  std::string out, info_file;
  int branching = 10, depth = 4, max_features = 500, every = 10, max_iterations = 12;
  long long max_descriptors = 400000;
  unsigned seed = 12345;
  double min_c = 0, max_c = 30, kelvin_per_count = 0.04, offset_k = 0;
  std::string radiometry_fff;
  bool quiet = false, verbose = false;
};

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

int runTrain(const VocabArgs& a) {
  if (a.out.empty() || (a.images.empty() && a.sessions.empty())) {
    std::cerr << "thermomap-cli vocab train: --out FILE and at least one --images DIR or --session DIR are required\n";
    return kUsage;
  }
  ThermalOrbParams orb;
  orb.min_celsius = a.min_c;
  orb.max_celsius = a.max_c;
  orb.max_features = a.max_features;
  std::vector<std::vector<BinaryDescriptor>> docs;
  std::size_t images_used = 0, images_empty = 0;
  auto addImage = [&](const ThermalFrame& f, const Radiometry& r) {
    auto feats = extractThermalOrb(f, r, orb);
    if (a.verbose) std::cerr << "  " << f.width << "x" << f.height << " frame " << f.index << ": " << feats.descriptors.size() << " features\n";
    if (feats.descriptors.size() < 10) {
      ++images_empty;
      return;
    }
    ++images_used;
    docs.push_back(std::move(feats.descriptors));
  };

  Radiometry plain;
  plain.kelvin_per_count = a.kelvin_per_count;
  plain.offset_k = a.offset_k;
  if (!a.radiometry_fff.empty()) plain = readFlirFff(a.radiometry_fff).radiometry();
  for (const auto& dir : a.images) {
    if (!fs::is_directory(dir)) throw InputError(dir + ": not a directory (--images)");
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file()) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    // TIFF/PNG frames carry no radiometry: --radiometry-fff (Planck constants of the same camera) or the
    // TLinear --kelvin-per-count/--offset-k apply.
    const Radiometry& folder = plain;
    for (const auto& f : files) {
      const std::string ext = lower(f.extension().string());
      if (ext == ".fff") {
        const FlirFrame ff = readFlirFff(f.string());
        addImage(ff.raw, ff.radiometry());
      } else if (ext == ".tif" || ext == ".tiff" || ext == ".png") {
        addImage(readThermalImage(f.string()), folder);
      }
    }
  }
  for (const auto& dir : a.sessions) {
    SessionReader s(dir);
    const std::size_t n = s.frames().size();
    for (std::size_t i = 0; i < n; i += std::size_t(std::max(1, a.every))) addImage(s.readFrame(i), s.calibration().radiometry);
  }
  if (docs.empty()) throw InputError("vocab train: no image gave ORB features in the " + std::to_string(a.min_c) +
                                     ".." + std::to_string(a.max_c) + " C range");
  // Bound the training set (deterministically) so training time stays predictable.
  std::size_t total = 0;
  for (const auto& d : docs) total += d.size();
  if (a.max_descriptors > 0 && total > std::size_t(a.max_descriptors)) {
    std::mt19937 rng(a.seed);
    const double keep = double(a.max_descriptors) / double(total);
    std::uniform_real_distribution<double> u(0, 1);
    for (auto& d : docs) d.erase(std::remove_if(d.begin(), d.end(), [&](const BinaryDescriptor&) { return u(rng) > keep; }), d.end());
    total = 0;
    for (const auto& d : docs) total += d.size();
  }
  VocabularyParams vp;
  vp.branching = a.branching;
  vp.depth = a.depth;
  vp.seed = a.seed;
  vp.max_iterations = a.max_iterations;
  const auto t0 = std::chrono::steady_clock::now();
  const Vocabulary v = Vocabulary::train(docs, vp);
  const double train_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  v.save(a.out);
  if (!a.quiet)
    std::cout << "trained on " << images_used << " images (" << images_empty << " without features), " << total
              << " descriptors in " << train_s << " s: " << v.words() << " words, branching " << v.branching()
              << ", depth " << v.depth() << "; wrote " << a.out << " (" << fs::file_size(a.out) << " bytes)\n";
  return kOk;
}

int runInfo(const VocabArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  const Vocabulary v = Vocabulary::load(a.info_file);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::cout << a.info_file << ": " << v.words() << " words, " << v.nodes() << " nodes, branching " << v.branching()
            << ", depth " << v.depth() << ", " << fs::file_size(a.info_file) << " bytes, loaded in " << ms << " ms\n";
  return kOk;
}

CommandRegistrar reg_vocab(80, [](CLI::App& app) {
  auto args = std::make_shared<VocabArgs>();
  auto* cmd = app.add_subcommand("vocab", "Bag-of-binary-words vocabulary for loop closing (train, info)");
  cmd->require_subcommand(1);
  auto* train = cmd->add_subcommand("train", "Train a vocabulary from thermal images and/or sessions");
  train->add_option("--images", args->images, "folder of thermal frames (.tiff/.png/.fff; repeatable)");
  train->add_option("--session", args->sessions, "session folder (repeatable)");
  train->add_option("--out", args->out, "vocabulary file to write (.tmvoc)");
  train->add_option("--branching", args->branching, "children per node (default 10)")->check(CLI::Range(2, 64));
  train->add_option("--depth", args->depth, "levels (default 4)")->check(CLI::Range(1, 8));
  train->add_option("--max-features", args->max_features, "ORB features per image (default 500)")->check(CLI::Range(10, 5000));
  train->add_option("--every", args->every, "use every N-th frame of a session (default 10)")->check(CLI::Range(1, 100000));
  train->add_option("--max-descriptors", args->max_descriptors, "subsample to at most this many (default 400000; 0: all)");
  train->add_option("--iterations", args->max_iterations, "k-majority iterations per node (default 12)");
  train->add_option("--seed", args->seed, "seeding RNG seed (default 12345)");
  train->add_option("--min-celsius", args->min_c, "temperature mapped to grey 0 (default 0)");
  train->add_option("--max-celsius", args->max_c, "temperature mapped to grey 255 (default 30)");
  train->add_option("--radiometry-fff", args->radiometry_fff, "FFF file whose Planck constants apply to TIFF/PNG frames");
  train->add_option("--kelvin-per-count", args->kelvin_per_count, "TLinear radiometry for TIFF/PNG without FFF (default 0.04)");
  train->add_option("--offset-k", args->offset_k, "TLinear offset (default 0)");
  train->add_flag("--quiet", args->quiet, "no summary");
  train->add_flag("--verbose", args->verbose, "features per image on stderr");
  train->callback([args] { guarded("vocab train", [&] { return runTrain(*args); }); });
  auto* info = cmd->add_subcommand("info", "Print a vocabulary's size and load time");
  info->add_option("file", args->info_file, "vocabulary file")->required();
  info->callback([args] { guarded("vocab info", [&] { return runInfo(*args); }); });
});

}  // namespace
}  // namespace thermomap::cli
