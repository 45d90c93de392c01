#include "thermomap/loop/vocabulary.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <sstream>

#include "thermomap/io/types.h"

namespace thermomap {
namespace {

constexpr char kMagic[8] = {'T', 'M', 'V', 'O', 'C', 'A', 'B', '1'};
constexpr std::uint32_t kVersion = 1;
constexpr std::size_t kHeaderBytes = 8 + 5 * 4;
constexpr std::size_t kNodeBytes = 4 + 32 + 4;

std::uint64_t fnv1a(const std::uint8_t* p, std::size_t n) {
  std::uint64_t h = 1469598103934665603ull;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}

struct TreeNode {
  BinaryDescriptor centre;
  std::vector<std::uint32_t> members;  // descriptor indices
  std::vector<std::unique_ptr<TreeNode>> children;
};

// k-means++ seeding in Hamming space, then k-majority iterations.
void cluster(const std::vector<BinaryDescriptor>& all, TreeNode& node, int k, int levels_left, int max_iter,
             std::mt19937& rng) {
  if (levels_left == 0) return;
  const auto& m = node.members;
  if (m.size() <= std::size_t(k)) {
    // Each (distinct) descriptor becomes a word of its own, as DBoW does with small clusters.
    for (std::uint32_t i : m) {
      bool dup = false;
      for (const auto& c : node.children)
        if (c->centre == all[i]) {
          c->members.push_back(i);
          dup = true;
          break;
        }
      if (dup) continue;
      auto c = std::make_unique<TreeNode>();
      c->centre = all[i];
      c->members.push_back(i);
      node.children.push_back(std::move(c));
    }
    if (node.children.size() == 1) node.children.clear();  // one word: the node itself is the leaf
    return;
  }
  std::vector<BinaryDescriptor> centres;
  centres.push_back(all[m[std::uniform_int_distribution<std::size_t>(0, m.size() - 1)(rng)]]);
  std::vector<double> d2(m.size(), 1e30);
  // Greedy k-means++ (as scikit-learn, with twice its trials): several seeds drawn with probability ~ D^2 per step, the one that
  // lowers the total potential most is kept; plain k-means++ too often seeds two centres in one cluster.
  const int trials = 2 + int(2.0 * std::log(double(k)));
  for (std::size_t i = 0; i < m.size(); ++i) {
    const double d = hamming(all[m[i]], centres[0]);
    d2[i] = d * d;
  }
  std::vector<double> trial_d2(m.size()), best_d2(m.size());
  while (int(centres.size()) < k) {
    double total = 0;
    for (double v : d2) total += v;
    if (total <= 0) break;  // every member equals a centre already
    double best_potential = 1e300;
    std::size_t best_pick = 0;
    for (int t = 0; t < trials; ++t) {
      double r = std::uniform_real_distribution<double>(0, total)(rng);
      std::size_t pick = m.size() - 1;
      for (std::size_t i = 0; i < m.size(); ++i) {
        r -= d2[i];
        if (r <= 0) {
          pick = i;
          break;
        }
      }
      double potential = 0;
      for (std::size_t i = 0; i < m.size(); ++i) {
        const double d = hamming(all[m[i]], all[m[pick]]);
        trial_d2[i] = std::min(d2[i], d * d);
        potential += trial_d2[i];
      }
      if (potential < best_potential) {
        best_potential = potential;
        best_pick = pick;
        best_d2.swap(trial_d2);
      }
    }
    centres.push_back(all[m[best_pick]]);
    d2.swap(best_d2);
    best_d2.resize(m.size());
  }
  const std::size_t kc = centres.size();
  std::vector<std::uint32_t> assign(m.size(), std::uint32_t(-1));
  for (int it = 0; it < max_iter; ++it) {
    bool changed = false;
    for (std::size_t i = 0; i < m.size(); ++i) {
      int best = 1 << 30;
      std::uint32_t bi = 0;
      for (std::size_t c = 0; c < kc; ++c) {
        const int d = hamming(all[m[i]], centres[c]);
        if (d < best) {
          best = d;
          bi = std::uint32_t(c);
        }
      }
      if (assign[i] != bi) {
        assign[i] = bi;
        changed = true;
      }
    }
    if (!changed) break;
    std::vector<std::vector<const BinaryDescriptor*>> groups(kc);
    for (std::size_t i = 0; i < m.size(); ++i) groups[assign[i]].push_back(&all[m[i]]);
    for (std::size_t c = 0; c < kc; ++c)
      if (!groups[c].empty()) centres[c] = majority(groups[c]);
  }
  std::vector<std::unique_ptr<TreeNode>> kids(kc);
  for (std::size_t c = 0; c < kc; ++c) {
    kids[c] = std::make_unique<TreeNode>();
    kids[c]->centre = centres[c];
  }
  for (std::size_t i = 0; i < m.size(); ++i) kids[assign[i]]->members.push_back(m[i]);
  for (auto& c : kids)
    if (!c->members.empty()) node.children.push_back(std::move(c));
  if (node.children.size() == 1) {  // could not split: leaf
    node.children.clear();
    return;
  }
  for (auto& c : node.children) cluster(all, *c, k, levels_left - 1, max_iter, rng);
}

struct Reader {
  const std::vector<std::uint8_t>& b;
  const std::string& what;
  std::size_t pos = 0;
  void need(std::size_t n, const char* field) {
    if (pos + n > b.size()) {
      std::ostringstream s;
      s << what << ": truncated at byte " << pos << " (reading " << field << ", " << n << " bytes, file has "
        << b.size() << ")";
      throw InputError(s.str());
    }
  }
  std::uint32_t u32(const char* field) {
    need(4, field);
    std::uint32_t v = 0;
    for (int i = 3; i >= 0; --i) v = (v << 8) | b[pos + std::size_t(i)];
    pos += 4;
    return v;
  }
};

void putU32(std::vector<std::uint8_t>& o, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) o.push_back(std::uint8_t(v >> (8 * i)));
}

}  // namespace

Vocabulary Vocabulary::train(const std::vector<std::vector<BinaryDescriptor>>& images, const VocabularyParams& p) {
  if (p.branching < 2 || p.depth < 1) throw InputError("vocabulary: branching must be >= 2 and depth >= 1");
  std::vector<BinaryDescriptor> all;
  std::vector<std::uint32_t> image_of;
  for (std::size_t i = 0; i < images.size(); ++i)
    for (const auto& d : images[i]) {
      all.push_back(d);
      image_of.push_back(std::uint32_t(i));
    }
  if (all.empty()) throw InputError("vocabulary: no training descriptors");
  TreeNode root;
  root.members.resize(all.size());
  for (std::size_t i = 0; i < all.size(); ++i) root.members[i] = std::uint32_t(i);
  std::mt19937 rng(p.seed);
  cluster(all, root, p.branching, p.depth, p.max_iterations, rng);

  Vocabulary v;
  v.branching_ = p.branching;
  v.depth_ = p.depth;
  // Breadth-first flattening; leaves get idf = log(N / n_i) over the training images.
  std::deque<std::pair<const TreeNode*, std::uint32_t>> q{{&root, 0u}};
  const double n_images = double(images.size());
  while (!q.empty()) {
    auto [tn, parent] = q.front();
    q.pop_front();
    Node n;
    n.parent = parent;
    n.centre = tn->centre;
    if (tn->children.empty() && tn != &root) {
      std::vector<std::uint32_t> imgs;
      for (std::uint32_t i : tn->members) imgs.push_back(image_of[i]);
      std::sort(imgs.begin(), imgs.end());
      const double ni = double(std::unique(imgs.begin(), imgs.end()) - imgs.begin());
      n.idf = float(std::log(n_images / ni));
    }
    const std::uint32_t self = std::uint32_t(v.nodes_.size());
    v.nodes_.push_back(n);
    for (const auto& c : tn->children) q.push_back({c.get(), self});
  }
  if (v.nodes_.size() == 1) {  // a single distinct descriptor: one word under the root
    Node n;
    n.centre = all[0];
    n.idf = 0;
    v.nodes_.push_back(n);
  }
  v.link();
  return v;
}

void Vocabulary::link() {
  words_.clear();
  for (auto& n : nodes_) {
    n.children = 0;
    n.first_child = 0;
    n.word = -1;
  }
  for (std::uint32_t i = 1; i < nodes_.size(); ++i) {
    Node& par = nodes_[nodes_[i].parent];
    if (par.children == 0) par.first_child = i;
    ++par.children;
  }
  for (std::uint32_t i = 1; i < nodes_.size(); ++i)
    if (nodes_[i].children == 0) {
      nodes_[i].word = std::int32_t(words_.size());
      words_.push_back(i);
    }
}

std::uint32_t Vocabulary::wordOf(const BinaryDescriptor& d) const {
  std::uint32_t n = 0;
  while (nodes_[n].children > 0) {
    const Node& node = nodes_[n];
    int best = 1 << 30;
    std::uint32_t bi = node.first_child;
    for (std::uint32_t c = node.first_child; c < node.first_child + node.children; ++c) {
      const int h = hamming(d, nodes_[c].centre);
      if (h < best) {
        best = h;
        bi = c;
      }
    }
    n = bi;
  }
  return std::uint32_t(nodes_[n].word);
}

BowVector Vocabulary::transform(const std::vector<BinaryDescriptor>& descriptors,
                                std::vector<std::uint32_t>* word_of_feature) const {
  BowVector v;
  if (word_of_feature) word_of_feature->clear();
  if (empty()) return v;
  std::vector<std::uint32_t> ws;
  ws.reserve(descriptors.size());
  for (const auto& d : descriptors) ws.push_back(wordOf(d));
  if (word_of_feature) *word_of_feature = ws;
  std::sort(ws.begin(), ws.end());
  double total = 0;
  for (std::size_t i = 0; i < ws.size();) {
    std::size_t j = i;
    while (j < ws.size() && ws[j] == ws[i]) ++j;
    const double w = double(j - i) * idf(ws[i]);
    if (w > 0) {
      v.push_back({ws[i], float(w)});
      total += w;
    }
    i = j;
  }
  if (total > 0)
    for (auto& e : v) e.second = float(e.second / total);
  return v;
}

std::vector<std::uint8_t> Vocabulary::toBytes() const {
  std::vector<std::uint8_t> o(kMagic, kMagic + 8);
  putU32(o, kVersion);
  putU32(o, std::uint32_t(branching_));
  putU32(o, std::uint32_t(depth_));
  putU32(o, std::uint32_t(nodes_.size()));
  putU32(o, std::uint32_t(words_.size()));
  o.reserve(o.size() + nodes_.size() * kNodeBytes + 8);
  for (const auto& n : nodes_) {
    putU32(o, n.parent);
    std::uint8_t b[32];
    n.centre.toBytes(b);
    o.insert(o.end(), b, b + 32);
    std::uint32_t f;
    const float idf = n.children == 0 && &n != &nodes_[0] ? n.idf : -1.f;
    std::memcpy(&f, &idf, 4);
    putU32(o, f);
  }
  const std::uint64_t h = fnv1a(o.data(), o.size());
  for (int i = 0; i < 8; ++i) o.push_back(std::uint8_t(h >> (8 * i)));
  return o;
}

Vocabulary Vocabulary::fromBytes(const std::vector<std::uint8_t>& bytes, const std::string& what) {
  Reader r{bytes, what};
  r.need(8, "magic");
  if (std::memcmp(bytes.data(), kMagic, 8) != 0)
    throw InputError(what + ": not a ThermoMap vocabulary (byte 0: expected magic \"TMVOCAB1\")");
  r.pos = 8;
  const std::uint32_t version = r.u32("version");
  if (version != kVersion)
    throw InputError(what + ": vocabulary version " + std::to_string(version) + " at byte 8; this build reads " +
                     std::to_string(kVersion));
  Vocabulary v;
  v.branching_ = int(r.u32("branching"));
  v.depth_ = int(r.u32("depth"));
  const std::uint32_t n_nodes = r.u32("node count");
  const std::uint32_t n_words = r.u32("word count");
  if (v.branching_ < 2 || v.depth_ < 1 || v.branching_ > 1000 || v.depth_ > 16)
    throw InputError(what + ": implausible branching/depth at byte 12 (" + std::to_string(v.branching_) + "/" +
                     std::to_string(v.depth_) + ")");
  if (n_nodes < 2 || n_words < 1 || n_words >= n_nodes)
    throw InputError(what + ": bad node/word counts at byte 20 (" + std::to_string(n_nodes) + " nodes, " +
                     std::to_string(n_words) + " words)");
  const std::size_t expected = kHeaderBytes + std::size_t(n_nodes) * kNodeBytes + 8;
  if (bytes.size() != expected)
    throw InputError(what + ": size " + std::to_string(bytes.size()) + " bytes, expected " +
                     std::to_string(expected) + " for " + std::to_string(n_nodes) + " nodes (truncated or padded)");
  std::uint64_t stored = 0;
  for (int i = 7; i >= 0; --i) stored = (stored << 8) | bytes[expected - 8 + std::size_t(i)];
  if (fnv1a(bytes.data(), expected - 8) != stored)
    throw InputError(what + ": checksum mismatch at byte " + std::to_string(expected - 8) + " (file corrupted)");
  v.nodes_.resize(n_nodes);
  for (std::uint32_t i = 0; i < n_nodes; ++i) {
    const std::size_t at = r.pos;
    Node& n = v.nodes_[i];
    n.parent = r.u32("node parent");
    if (i > 0 && n.parent >= i)
      throw InputError(what + ": node " + std::to_string(i) + " at byte " + std::to_string(at) +
                       ": parent must precede it (breadth-first order)");
    n.centre = BinaryDescriptor::fromBytes(&bytes[r.pos]);
    r.pos += 32;
    const std::uint32_t f = r.u32("node idf");
    std::memcpy(&n.idf, &f, 4);
  }
  v.link();
  if (v.words_.size() != n_words)
    throw InputError(what + ": header says " + std::to_string(n_words) + " words, the tree has " +
                     std::to_string(v.words_.size()));
  for (std::uint32_t w : v.words_)
    if (!(v.nodes_[w].idf >= 0) || !std::isfinite(v.nodes_[w].idf))
      throw InputError(what + ": leaf node " + std::to_string(w) + " has no valid idf weight");
  return v;
}

void Vocabulary::save(const std::string& path) const {
  const auto b = toBytes();
  std::ofstream o(path, std::ios::binary);
  if (!o) throw InputError(path + ": cannot open for writing");
  o.write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
  if (!o) throw InputError(path + ": write failed");
}

Vocabulary Vocabulary::load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open vocabulary");
  std::vector<std::uint8_t> b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return fromBytes(b, path);
}

double l1Score(const BowVector& a, const BowVector& b) {
  // For L1-normalised vectors |a - b|_1 = 2 - sum over common words (|a_i| + |b_i| - |a_i - b_i|).
  double s = 0;
  auto i = a.begin(), j = b.begin();
  while (i != a.end() && j != b.end()) {
    if (i->first < j->first) ++i;
    else if (j->first < i->first) ++j;
    else {
      s += double(i->second) + double(j->second) - std::abs(double(i->second) - double(j->second));
      ++i;
      ++j;
    }
  }
  return 0.5 * s;
}

int commonWords(const BowVector& a, const BowVector& b) {
  int n = 0;
  auto i = a.begin(), j = b.begin();
  while (i != a.end() && j != b.end()) {
    if (i->first < j->first) ++i;
    else if (j->first < i->first) ++j;
    else {
      ++n;
      ++i;
      ++j;
    }
  }
  return n;
}

std::string defaultVocabularyPath() {
  if (const char* e = std::getenv("THERMOMAP_VOCABULARY")) return e;
#ifdef THERMOMAP_DEFAULT_VOCABULARY
  return THERMOMAP_DEFAULT_VOCABULARY;
#else
  return "resources/vocabulary/thermal_orb_k10d4.tmvoc";
#endif
}

}  // namespace thermomap
