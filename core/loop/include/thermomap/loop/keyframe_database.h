#pragma once
// Keyframe database with an inverted index (word -> keyframes holding it) and the paper's loop query:
// L1 score normalised by the score of the query against the previous keyframe, eta = s(v_c, v_q) / s(v_c, v_prev);
// keyframes close in time/index to the query excluded; candidates must share enough words with the query
// (common-word ratio check); neighbouring candidates grouped into islands, the best island wins.
#include <cstdint>
#include <vector>

#include "thermomap/loop/vocabulary.h"

namespace thermomap {

struct LoopQueryParams {
  int exclude_recent_keyframes = 20;     // the last N entries before the query are never candidates
  double exclude_recent_s = 20.0;        // nor entries closer in time than this
  double min_prior_score = 0.005;        // s(v_c, v_prev) below this: the query is not normalisable, skipped
  double min_normalised_score = 0.35;    // eta threshold
  double min_raw_score = 0.0;            // optional absolute floor on s
  double min_common_ratio = 0.8;         // common words >= ratio * (most common words of any old entry)
  double min_common_fraction = 0.05;     // and >= fraction * (words of the query)
  int island_gap = 3;                    // entries at most this many ids apart form one island
  int max_candidates = 3;                // best entries returned (best island first)
};

struct LoopCandidate {
  int entry = -1;            // database entry id (the keyframe id passed to add())
  std::int64_t stamp_ns = 0;
  double score = 0;          // s
  double normalised = 0;     // eta
  int common = 0;            // common words
  double island_score = 0;   // sum of eta over the island
};

struct LoopQueryResult {
  double prior_score = 0;            // s(v_c, v_prev)
  int entries_scored = 0;            // old entries sharing a word with the query
  int passed_score = 0, passed_common = 0;
  std::vector<LoopCandidate> candidates;  // empty: no loop candidate
};

class KeyframeDatabase {
 public:
  // Entries must be added in time order; `id` is the keyframe id (any increasing integers).
  void add(int id, std::int64_t stamp_ns, const BowVector& v);
  std::size_t size() const { return entries_.size(); }
  const BowVector& vector(std::size_t i) const { return entries_[i].v; }

  // Scores every old entry against `v` (not added). `previous` is the BoW vector of the keyframe before the query.
  LoopQueryResult query(int id, std::int64_t stamp_ns, const BowVector& v, const BowVector& previous,
                        const LoopQueryParams& params) const;

 private:
  struct Entry {
    int id;
    std::int64_t stamp_ns;
    BowVector v;
  };
  std::vector<Entry> entries_;
  std::vector<std::vector<std::pair<std::uint32_t, float>>> inverted_;  // word -> (entry index, weight)
};

}  // namespace thermomap
