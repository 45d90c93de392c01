// Vocabulary training on synthetic descriptor sets with known clusters, scoring, and the binary file format.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include "thermomap/io/types.h"
#include "thermomap/loop/vocabulary.h"

using namespace thermomap;

namespace {

BinaryDescriptor randomDescriptor(std::mt19937_64& rng) {
  BinaryDescriptor d;
  for (auto& w : d.bits) w = rng();
  return d;
}

// `flips` random bits of `d` inverted.
BinaryDescriptor perturb(const BinaryDescriptor& d, int flips, std::mt19937_64& rng) {
  BinaryDescriptor o = d;
  std::uniform_int_distribution<int> bit(0, 255);
  for (int i = 0; i < flips; ++i) {
    const int b = bit(rng);
    o.setBit(b, !o.bit(b));
  }
  return o;
}

struct Clusters {
  std::vector<BinaryDescriptor> centres;
  std::vector<std::vector<BinaryDescriptor>> images;   // each image: members of a few clusters
  std::vector<std::vector<int>> labels;
};

Clusters makeClusters(int n_clusters, int per_image, int n_images, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Clusters c;
  for (int i = 0; i < n_clusters; ++i) c.centres.push_back(randomDescriptor(rng));
  std::uniform_int_distribution<int> pick(0, n_clusters - 1);
  for (int im = 0; im < n_images; ++im) {
    c.images.emplace_back();
    c.labels.emplace_back();
    for (int k = 0; k < per_image; ++k) {
      const int l = pick(rng);
      c.images.back().push_back(perturb(c.centres[std::size_t(l)], 12, rng));
      c.labels.back().push_back(l);
    }
  }
  return c;
}

}  // namespace

TEST(BinaryDescriptor, MajorityIsPerBitMedian) {
  BinaryDescriptor a, b, c;
  a.bits = {0b0111, 0, 0, 1};
  b.bits = {0b0011, 0, 0, 0};
  c.bits = {0b0001, 0, 0, 1};
  const BinaryDescriptor m = majority({&a, &b, &c});
  EXPECT_EQ(m.bits[0], 0b0011u);
  EXPECT_EQ(m.bits[3], 1u);
  EXPECT_EQ(hamming(a, c), 2 + 0);
}

TEST(BinaryDescriptor, BytesRoundTrip) {
  std::mt19937_64 rng(3);
  const BinaryDescriptor d = randomDescriptor(rng);
  std::uint8_t b[32];
  d.toBytes(b);
  EXPECT_EQ(BinaryDescriptor::fromBytes(b), d);
  EXPECT_EQ(d.bit(0), bool(b[0] & 1));
  EXPECT_EQ(d.bit(9), bool(b[1] & 2));
}

TEST(Vocabulary, KMajorityRecoversKnownClusters) {
  // 16 well-separated clusters, branching 16, depth 1: each cluster must map to exactly one word, and
  // different clusters to different words.
  for (std::uint32_t seed : {1u, 2u, 3u, 12345u}) {
  SCOPED_TRACE(seed);
  const Clusters c = makeClusters(16, 40, 30, 7 + seed);
  VocabularyParams p;
  p.branching = 16;
  p.depth = 1;
  p.seed = seed;
  const Vocabulary v = Vocabulary::train(c.images, p);
  ASSERT_EQ(v.words(), 16u);
  std::vector<int> word_of_cluster(16, -1);
  for (std::size_t im = 0; im < c.images.size(); ++im)
    for (std::size_t k = 0; k < c.images[im].size(); ++k) {
      const int w = int(v.wordOf(c.images[im][k]));
      int& expected = word_of_cluster[std::size_t(c.labels[im][k])];
      if (expected < 0) expected = w;
      EXPECT_EQ(w, expected) << "cluster " << c.labels[im][k] << " split over words";
    }
  std::vector<int> sorted = word_of_cluster;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(std::unique(sorted.begin(), sorted.end()), sorted.end()) << "two clusters share a word";
  // A fresh member of a cluster (not in training) lands in that cluster's word.
  std::mt19937_64 rng(99);
  for (int l = 0; l < 16; ++l) EXPECT_EQ(int(v.wordOf(perturb(c.centres[std::size_t(l)], 12, rng))), word_of_cluster[std::size_t(l)]);
  }
}

TEST(Vocabulary, HierarchyAndDeterminism) {
  const Clusters c = makeClusters(64, 50, 40, 11);
  VocabularyParams p;
  p.branching = 4;
  p.depth = 3;
  const Vocabulary a = Vocabulary::train(c.images, p);
  const Vocabulary b = Vocabulary::train(c.images, p);
  EXPECT_LE(a.words(), 64u);
  EXPECT_GE(a.words(), 32u);
  EXPECT_EQ(a.toBytes(), b.toBytes()) << "training must be deterministic for a fixed seed";
  p.seed = 4242;
  const Vocabulary d = Vocabulary::train(c.images, p);
  EXPECT_NE(a.toBytes(), d.toBytes());
}

TEST(Vocabulary, TfIdfAndScores) {
  const Clusters c = makeClusters(32, 60, 40, 21);
  VocabularyParams p;
  p.branching = 32;
  p.depth = 1;
  const Vocabulary v = Vocabulary::train(c.images, p);
  const BowVector a = v.transform(c.images[0]);
  double sum = 0;
  for (const auto& e : a) sum += e.second;
  EXPECT_NEAR(sum, 1.0, 1e-5);
  EXPECT_NEAR(l1Score(a, a), 1.0, 1e-6);
  // Same clusters re-observed with new noise score high; a different image of random clusters lower.
  std::mt19937_64 rng(5);
  std::vector<BinaryDescriptor> again;
  for (std::size_t k = 0; k < c.images[0].size(); ++k)
    again.push_back(perturb(c.centres[std::size_t(c.labels[0][k])], 12, rng));
  const double same = l1Score(a, v.transform(again));
  const double other = l1Score(a, v.transform(c.images[1]));
  EXPECT_GT(same, 0.95);
  EXPECT_LT(other, 0.7);
  EXPECT_GT(same, other + 0.3);
  // Disjoint vectors score 0; the score is symmetric.
  const BowVector x{{1, 0.5f}, {2, 0.5f}}, y{{3, 1.0f}}, z{{2, 0.25f}, {3, 0.75f}};
  EXPECT_DOUBLE_EQ(l1Score(x, y), 0.0);
  EXPECT_NEAR(l1Score(x, z), 1.0 - 0.5 * (0.5 + 0.25 + 0.75), 1e-7);
  EXPECT_NEAR(l1Score(z, x), l1Score(x, z), 1e-12);
  EXPECT_EQ(commonWords(x, z), 1);
}

TEST(Vocabulary, WordInEveryImageWeighsNothing) {
  std::mt19937_64 rng(1);
  const BinaryDescriptor everywhere = randomDescriptor(rng), rare = randomDescriptor(rng);
  std::vector<std::vector<BinaryDescriptor>> images(10, std::vector<BinaryDescriptor>{everywhere});
  images[0].push_back(rare);
  VocabularyParams p;
  p.branching = 2;
  p.depth = 1;
  const Vocabulary v = Vocabulary::train(images, p);
  ASSERT_EQ(v.words(), 2u);
  EXPECT_FLOAT_EQ(v.idf(v.wordOf(everywhere)), 0.f);
  EXPECT_NEAR(v.idf(v.wordOf(rare)), std::log(10.0), 1e-5);
  const BowVector b = v.transform(images[0]);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b[0].first, v.wordOf(rare));
}

TEST(Vocabulary, FileRoundTripAndErrors) {
  const Clusters c = makeClusters(20, 30, 20, 31);
  VocabularyParams p;
  p.branching = 5;
  p.depth = 2;
  const Vocabulary v = Vocabulary::train(c.images, p);
  const auto dir = std::filesystem::temp_directory_path() / "tm_loop_vocab_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "v.tmvoc").string();
  v.save(path);
  const Vocabulary l = Vocabulary::load(path);
  EXPECT_EQ(l.toBytes(), v.toBytes());
  EXPECT_EQ(l.branching(), 5);
  EXPECT_EQ(l.depth(), 2);
  for (const auto& d : c.images[3]) EXPECT_EQ(l.wordOf(d), v.wordOf(d));

  auto bytes = v.toBytes();
  auto expectError = [&](std::vector<std::uint8_t> b, const std::string& needle) {
    try {
      Vocabulary::fromBytes(b, "bad.tmvoc");
      ADD_FAILURE() << "no error for " << needle;
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("bad.tmvoc"), std::string::npos) << msg;
      EXPECT_NE(msg.find(needle), std::string::npos) << msg;
    }
  };
  auto wrong_magic = bytes;
  wrong_magic[0] = 'X';
  expectError(wrong_magic, "magic");
  auto wrong_version = bytes;
  wrong_version[8] = 9;
  expectError(wrong_version, "version 9");
  expectError(std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + 100), "expected");
  expectError(std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + 10), "truncated");
  auto flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x40;
  expectError(flipped, "checksum");
  EXPECT_THROW(Vocabulary::load((dir / "missing.tmvoc").string()), InputError);
  std::filesystem::remove_all(dir);
}
