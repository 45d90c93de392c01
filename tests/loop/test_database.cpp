// Keyframe database: normalised score, recent keyframes excluded, common-word ratio check, islands.
#include <gtest/gtest.h>

#include <random>

#include "thermomap/loop/keyframe_database.h"

using namespace thermomap;

namespace {

// A place: a random set of words; an observation of it keeps most of them and adds a few random ones.
std::vector<std::uint32_t> place(std::mt19937& rng, int n = 80) {
  std::uniform_int_distribution<std::uint32_t> w(0, 9999);
  std::vector<std::uint32_t> p;
  for (int i = 0; i < n; ++i) p.push_back(w(rng));
  return p;
}

BowVector observe(const std::vector<std::uint32_t>& words, double keep, int extra, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  std::uniform_int_distribution<std::uint32_t> w(0, 9999);
  std::vector<std::uint32_t> ws;
  for (auto x : words)
    if (u(rng) < keep) ws.push_back(x);
  for (int i = 0; i < extra; ++i) ws.push_back(w(rng));
  std::sort(ws.begin(), ws.end());
  ws.erase(std::unique(ws.begin(), ws.end()), ws.end());
  BowVector v;
  for (auto x : ws) v.push_back({x, float(1.0 / double(ws.size()))});
  return v;
}

constexpr std::int64_t kSec = 1000000000;

}  // namespace

TEST(KeyframeDatabase, FindsRevisitWithNormalisedScore) {
  std::mt19937 rng(1);
  KeyframeDatabase db;
  LoopQueryParams P;
  P.exclude_recent_keyframes = 5;
  P.exclude_recent_s = 3;
  // 60 keyframes along a path, one second apart, each a new place; neighbours share a third of their words.
  std::vector<std::vector<std::uint32_t>> places;
  for (int i = 0; i < 60; ++i) {
    auto p = place(rng);
    if (i > 0)
      for (int k = 0; k < 25; ++k) p[std::size_t(k)] = places.back()[std::size_t(k + 40)];
    places.push_back(p);
  }
  std::vector<BowVector> vs;
  for (int i = 0; i < 60; ++i) {
    vs.push_back(observe(places[std::size_t(i)], 0.8, 10, rng));
    db.add(i, i * kSec, vs.back());
  }
  // Revisit of place 12 at keyframe 100.
  const BowVector q = observe(places[12], 0.8, 10, rng);
  const BowVector prev = observe(places[12], 0.4, 40, rng);  // the keyframe before, partly the same view
  const LoopQueryResult r = db.query(100, 100 * kSec, q, prev, P);
  ASSERT_FALSE(r.candidates.empty());
  EXPECT_EQ(r.candidates[0].entry, 12);
  EXPECT_GT(r.candidates[0].normalised, 1.0);  // better than the previous keyframe
  EXPECT_NEAR(r.candidates[0].normalised, r.candidates[0].score / r.prior_score, 1e-12);
  EXPECT_NEAR(r.candidates[0].score, l1Score(q, vs[12]), 1e-6);
  // The island around 12 includes its neighbours (they share words with it) and sums their scores.
  EXPECT_GE(r.candidates[0].island_score, r.candidates[0].normalised);

  // The same place queried as a recent keyframe (index within the exclusion) gives nothing.
  const LoopQueryResult recent = db.query(14, 14 * kSec, q, prev, P);
  for (const auto& c : recent.candidates) EXPECT_LT(c.entry, 14 - P.exclude_recent_keyframes);
  for (const auto& c : recent.candidates) EXPECT_NE(c.entry, 12);

  // A new place gives no candidate.
  const LoopQueryResult none = db.query(101, 101 * kSec, observe(place(rng), 0.8, 10, rng), prev, P);
  EXPECT_TRUE(none.candidates.empty());
}

TEST(KeyframeDatabase, NormalisationRejectsWhenPreviousIsMoreSimilar) {
  // A scene that looks the same everywhere (a corridor): every old entry scores about as high as the previous
  // keyframe, so eta stays near 1 and a threshold above it rejects them all.
  std::mt19937 rng(2);
  const auto same = place(rng, 60);
  KeyframeDatabase db;
  for (int i = 0; i < 40; ++i) db.add(i, i * kSec, observe(same, 0.7, 20, rng));
  LoopQueryParams P;
  P.exclude_recent_keyframes = 3;
  P.exclude_recent_s = 0;
  P.min_normalised_score = 1.3;
  const BowVector q = observe(same, 0.7, 20, rng), prev = observe(same, 0.7, 20, rng);
  const LoopQueryResult r = db.query(50, 50 * kSec, q, prev, P);
  EXPECT_GT(r.entries_scored, 30);
  EXPECT_TRUE(r.candidates.empty());
  // A low previous score (the camera turned fast) makes the query unnormalisable: skipped.
  P.min_normalised_score = 0.1;
  P.min_prior_score = 0.9;
  EXPECT_TRUE(db.query(50, 50 * kSec, q, prev, P).candidates.empty());
}

TEST(KeyframeDatabase, CommonWordCheck) {
  // Entry 0 shares few but heavy words with the query (high score), entry 1 many light ones.
  KeyframeDatabase db;
  BowVector heavy{{1, 0.6f}, {2, 0.4f}};
  BowVector many;
  for (std::uint32_t w = 10; w < 50; ++w) many.push_back({w, 1.f / 40.f});
  db.add(0, 0, heavy);
  db.add(1, 1 * kSec, many);
  BowVector q{{1, 0.3f}, {2, 0.2f}};
  for (std::uint32_t w = 10; w < 50; ++w) q.push_back({w, 0.5f / 40.f});
  LoopQueryParams P;
  P.exclude_recent_keyframes = 0;
  P.exclude_recent_s = 0;
  P.min_normalised_score = 0.1;
  P.island_gap = 0;
  const BowVector prev{{1, 1.0f}};
  P.min_common_ratio = 0.0;
  P.min_common_fraction = 0.0;
  auto r = db.query(10, 10 * kSec, q, prev, P);
  ASSERT_EQ(r.candidates.size(), 2u);
  // With the ratio check, entry 0 (2 common words vs 40 for the best) is dropped.
  P.min_common_ratio = 0.8;
  r = db.query(10, 10 * kSec, q, prev, P);
  ASSERT_EQ(r.candidates.size(), 1u);
  EXPECT_EQ(r.candidates[0].entry, 1);
  EXPECT_EQ(r.candidates[0].common, 40);
  EXPECT_EQ(r.passed_score, 2);
  EXPECT_EQ(r.passed_common, 1);
}

TEST(KeyframeDatabase, IslandsGroupNeighbours) {
  // Entries 10..13 all match moderately (one island), entry 30 alone matches a little better: the island wins.
  std::mt19937 rng(3);
  const auto target = place(rng, 80);
  KeyframeDatabase db;
  for (int i = 0; i < 40; ++i) {
    BowVector v;
    if (i >= 10 && i <= 13) v = observe(target, 0.5, 40, rng);
    else if (i == 30) v = observe(target, 0.6, 30, rng);
    else v = observe(place(rng), 0.8, 10, rng);
    db.add(i, i * kSec, v);
  }
  LoopQueryParams P;
  P.exclude_recent_keyframes = 3;
  P.exclude_recent_s = 0;
  P.min_normalised_score = 0.5;
  P.min_common_ratio = 0.3;
  P.island_gap = 2;
  const BowVector q = observe(target, 0.9, 5, rng);
  const LoopQueryResult r = db.query(60, 60 * kSec, q, observe(target, 0.5, 40, rng), P);
  ASSERT_FALSE(r.candidates.empty());
  EXPECT_GE(r.candidates[0].entry, 10);
  EXPECT_LE(r.candidates[0].entry, 13);
  EXPECT_GT(r.candidates[0].island_score, 2 * r.candidates[0].normalised);
}
