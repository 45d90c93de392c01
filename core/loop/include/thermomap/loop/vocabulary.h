#pragma once
// Vocabulary tree of binary words (the bag of binary words of Galvez-Lopez & Tardos, written here):
// hierarchical k-majority clustering of binary descriptors (k-medians in Hamming space, the centre of a
// cluster is the per-bit majority of its members; k-means++ seeding with a fixed seed, so training is
// deterministic), `branching` children per node, `depth` levels; the leaves are the words, weighted by
// their inverse document frequency over the training images (TF-IDF). Words are numbered 0..words()-1.
//
// File format (little-endian, see docs/loop-closure.md): magic "TMVOCAB1", u32 version, u32 branching,
// u32 depth, u32 node count, u32 word count, then per node in breadth-first order {u32 parent,
// 32 descriptor bytes, f32 idf (leaves) or -1 (inner)}, then u64 FNV-1a checksum of everything before.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "thermomap/loop/binary_descriptor.h"

namespace thermomap {

struct VocabularyParams {
  int branching = 10;
  int depth = 4;
  int max_iterations = 12;      // k-majority iterations per node
  std::uint32_t seed = 12345;   // k-means++ seeding
};

// Sparse bag-of-words vector: (word, weight) sorted by word, L1-normalised (weights sum to 1).
using BowVector = std::vector<std::pair<std::uint32_t, float>>;

class Vocabulary {
 public:
  Vocabulary() = default;

  // One descriptor set per training image (the images give the document frequencies).
  static Vocabulary train(const std::vector<std::vector<BinaryDescriptor>>& images, const VocabularyParams& params);

  // Throws InputError naming the file, the byte offset and what was expected.
  static Vocabulary load(const std::string& path);
  void save(const std::string& path) const;
  static Vocabulary fromBytes(const std::vector<std::uint8_t>& bytes, const std::string& what);
  std::vector<std::uint8_t> toBytes() const;

  bool empty() const { return words_.empty(); }
  int branching() const { return branching_; }
  int depth() const { return depth_; }
  std::size_t words() const { return words_.size(); }
  std::size_t nodes() const { return nodes_.size(); }
  float idf(std::uint32_t word) const { return nodes_[words_[word]].idf; }

  // The word of one descriptor (greedy descent: nearest child at each level).
  std::uint32_t wordOf(const BinaryDescriptor& d) const;
  // TF-IDF vector of a descriptor set (L1-normalised); `word_of_feature` (optional) gets each one's word.
  BowVector transform(const std::vector<BinaryDescriptor>& descriptors,
                      std::vector<std::uint32_t>* word_of_feature = nullptr) const;

 private:
  struct Node {
    std::uint32_t parent = 0;
    BinaryDescriptor centre;
    float idf = -1.f;                     // leaves only
    std::uint32_t first_child = 0, children = 0;  // derived (breadth-first layout)
    std::int32_t word = -1;
  };
  void link();  // children ranges and word ids from the parents (after load / train)
  int branching_ = 0, depth_ = 0;
  std::vector<Node> nodes_;                // node 0 is the root
  std::vector<std::uint32_t> words_;      // word -> node
};

// L1 score of the paper: s = 1 - 0.5 | a/|a| - b/|b| |_1, in [0, 1] (1: identical). Vectors L1-normalised.
double l1Score(const BowVector& a, const BowVector& b);
// Number of words present in both vectors.
int commonWords(const BowVector& a, const BowVector& b);

// The vocabulary shipped in resources/vocabulary/ (source tree path compiled in; THERMOMAP_VOCABULARY
// in the environment overrides it).
std::string defaultVocabularyPath();

}  // namespace thermomap
