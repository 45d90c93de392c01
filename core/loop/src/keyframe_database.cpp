#include "thermomap/loop/keyframe_database.h"

#include <algorithm>
#include <cmath>

namespace thermomap {

void KeyframeDatabase::add(int id, std::int64_t stamp_ns, const BowVector& v) {
  const std::uint32_t e = std::uint32_t(entries_.size());
  entries_.push_back({id, stamp_ns, v});
  for (const auto& [w, x] : v) {
    if (w >= inverted_.size()) inverted_.resize(std::size_t(w) + 1);
    inverted_[w].push_back({e, x});
  }
}

LoopQueryResult KeyframeDatabase::query(int id, std::int64_t stamp_ns, const BowVector& v, const BowVector& previous,
                                        const LoopQueryParams& P) const {
  LoopQueryResult res;
  res.prior_score = l1Score(v, previous);
  if (v.empty() || res.prior_score < P.min_prior_score) return res;

  // Old enough entries: not among the last N and not closer in time than exclude_recent_s.
  const std::size_t n = entries_.size();
  std::vector<char> eligible(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const bool recent_index = id - entries_[i].id <= P.exclude_recent_keyframes;
    const bool recent_time = std::abs(double(stamp_ns - entries_[i].stamp_ns)) * 1e-9 < P.exclude_recent_s;
    eligible[i] = !recent_index && !recent_time;
  }
  // Accumulate the L1 score through the inverted index: s = 0.5 * sum_common (a + b - |a - b|).
  std::vector<double> score(n, 0.0);
  std::vector<int> common(n, 0);
  for (const auto& [w, x] : v) {
    if (w >= inverted_.size()) continue;
    for (const auto& [e, y] : inverted_[w]) {
      if (!eligible[e]) continue;
      score[e] += 0.5 * (double(x) + double(y) - std::abs(double(x) - double(y)));
      ++common[e];
    }
  }
  int max_common = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (common[i] > 0) {
      ++res.entries_scored;
      max_common = std::max(max_common, common[i]);
    }
  const int min_common =
      std::max(int(std::ceil(P.min_common_ratio * max_common)), int(std::ceil(P.min_common_fraction * double(v.size()))));

  std::vector<LoopCandidate> passed;
  for (std::size_t i = 0; i < n; ++i) {
    if (common[i] == 0) continue;
    const double eta = score[i] / res.prior_score;
    if (eta < P.min_normalised_score || score[i] < P.min_raw_score) continue;
    ++res.passed_score;
    if (common[i] < std::max(1, min_common)) continue;
    ++res.passed_common;
    LoopCandidate c;
    c.entry = entries_[i].id;
    c.stamp_ns = entries_[i].stamp_ns;
    c.score = score[i];
    c.normalised = eta;
    c.common = common[i];
    passed.push_back(c);
  }
  if (passed.empty()) return res;
  // Islands: candidates sorted by id, split where ids jump by more than island_gap.
  std::sort(passed.begin(), passed.end(), [](const auto& a, const auto& b) { return a.entry < b.entry; });
  struct Island {
    double score = 0;
    std::vector<LoopCandidate> members;
  };
  std::vector<Island> islands;
  for (const auto& c : passed) {
    if (islands.empty() || c.entry - islands.back().members.back().entry > P.island_gap) islands.emplace_back();
    islands.back().score += c.normalised;
    islands.back().members.push_back(c);
  }
  std::sort(islands.begin(), islands.end(), [](const Island& a, const Island& b) { return a.score > b.score; });
  for (const auto& isl : islands) {
    auto members = isl.members;
    std::sort(members.begin(), members.end(), [](const auto& a, const auto& b) { return a.normalised > b.normalised; });
    for (auto& m : members) {
      if (int(res.candidates.size()) >= P.max_candidates) break;
      m.island_score = isl.score;
      res.candidates.push_back(m);
    }
    if (int(res.candidates.size()) >= P.max_candidates) break;
  }
  return res;
}

}  // namespace thermomap
