#pragma once
// Global localization on the topological map (thesis ch. 3.2-3.4): which node's panorama does a
// query panorama (or a single 45-degree view, ch. 3.4.2) show? The map's nodes are re-ranked by
// their vocabulary-tree similarity to the query (Nister and Stewenius 2006, thesis 3.4.1), then
// verified geometrically (place_matching.h) in that order: the top k, or any-time until one node
// is convincing or a time budget ends, or all of them. The node with the most inliers wins.
//
// The daemon's `localize` command is meant to be a thin wrapper: a Localizer built from the map's
// node signatures and its stored vocabulary, Localize() per query, and a rebuilt vocabulary
// written back when the result says the stored one was stale.
#include <memory>
#include <string>
#include <vector>

#include "navigation/place_matching.h"
#include "navigation/place_signature.h"
#include "perception/vocabulary_tree/vocabulary_database.h"
#include "perception/vocabulary_tree/vocabulary_tree.h"

namespace robotd::navigation {

// One node of the map as localization sees it.
struct MapPlace {
  std::string name;
  PlaceSignature signature;
};

struct PlaceVocabularyOptions {
  // 10^4 leaves: the map's nodes are the only training data (thesis 3.4.1), a few thousand
  // descriptors each; with fewer leaves than a node has descriptors every node holds every word
  // and the IDF weights (eq. 6.2) vanish.
  perception::TreeShape shape{10, 4};
  // Training descriptors at most (an even sample of all nodes' rows); bounds the training time.
  int max_training_descriptors = 100000;
  uint64_t seed = 1;    // k-means++ seeding
  int num_threads = 1;  // training threads (1: the daemon's navigator thread does it)
  perception::VocabularyDatabaseOptions database;  // thesis ch. 6 defaults (all nodes, L1)

  void Check() const;  // throws std::invalid_argument naming the field
};

// Trains a tree on the nodes' descriptors and indexes each node as the document labelled with
// its name, in node order. Nodes without features become empty documents.
std::shared_ptr<const perception::VocabularyDatabase> BuildPlaceVocabulary(
    const std::vector<MapPlace>& nodes, const PlaceVocabularyOptions& options = {});

enum class VerificationMode {
  kTopK,        // verify the k best re-ranked nodes (thesis 3.2)
  kAnyTime,     // verify in ranked order until a node is convincing or the time budget ends
  kExhaustive,  // verify every node (the thesis' original method; no vocabulary needed)
};

struct LocalizerOptions {
  // Detector combination used from the signatures (Table 3.1; the thesis' best: M+HA+HE).
  // Features of other detectors are ignored; "" uses every feature.
  std::string detectors = "M+HA+HE";
  PlaceMatchOptions matching;  // ratio test, reciprocal, 4-point RANSAC
  VerificationMode mode = VerificationMode::kTopK;
  int top_k =
      5;  // nodes verified in kTopK mode; thesis Fig. 3.4: the right node is in the top 5 85% of the time
  // kAnyTime: stop at the first node with at least this many inliers and this inlier ratio
  // (inliers / descriptor matches; thesis 3.2 "until a node with a certain ratio of inliers is met").
  int accept_inliers = 40;
  double accept_inlier_ratio = 0.3;
  double time_budget_s = 1.0;  // kAnyTime: no further node is started after this, seconds
  int min_verified = 2;        // kAnyTime: verify at least this many (a runner-up for the confidence)
  // Inliers at which the confidence's support factor b / (b + scale) is one half.
  double confidence_inlier_scale = 10;
  PlaceVocabularyOptions vocabulary;  // for RebuildVocabulary()
  // true: every node's nearest-neighbour indices are built by the constructor (fast queries);
  // false: a node's are built when it is verified (maps too large to index in memory).
  bool index_nodes_up_front = true;

  void Check() const;  // throws std::invalid_argument naming the field
};

// What one verified node showed.
struct NodeEvidence {
  int node = -1;
  int vt_rank = -1;        // position in the re-ranking (0 = most similar); -1 without re-ranking
  double vt_distance = 2;  // eq. 6.3 distance; 2 (the maximum) when the query shares no word
  int matches = 0;
  int inliers = 0;
  double yaw_rad = 0;
  double translation_direction_rad = 0;
};

struct LocalizationTimings {
  double reranking_s = 0;     // vocabulary-tree quantization and scoring of the query
  double matching_s = 0;      // descriptor matching, all verified nodes
  double verification_s = 0;  // RANSAC, all verified nodes
  double total_s = 0;         // everything, including indexing the query
};

struct LocalizationResult {
  bool localized = false;  // the best node passed the essential-matrix test (min_inliers)
  int node = -1;           // index into the map's nodes; -1 when not localized
  std::string node_name;
  int runner_up = -1;  // the verified node with the second most inliers; -1 if none or not localized
  std::string runner_up_name;
  int inliers = 0;
  int runner_up_inliers = 0;
  // (1 - (r + 1) / (b + 1)) * b / (b + scale) for b = inliers, r = runner_up_inliers: near 1 for a
  // clear winner with strong support, near 0 when two nodes tie or the support is weak.
  double confidence = 0;
  double yaw_rad = 0;                    // query heading - node heading (the visual compass)
  double translation_direction_rad = 0;  // bearing of the query position seen from the node
  bool reranked = false;                 // the vocabulary tree ordered the verification
  std::vector<int> ranking;              // node order used (re-ranked, or map order)
  std::vector<NodeEvidence> verified;    // in verification order
  LocalizationTimings timings;
  std::vector<std::string> warnings;  // e.g. a stale vocabulary (the search was exhaustive)
};

class Localizer {
 public:
  // Nodes whose signature is inconsistent (descriptor rows not matching the features) are kept
  // but never matched, with a warning in construction_warnings(). `vocabulary` may be null or
  // stale (its documents are not the nodes' names in order): Localize() then verifies every node
  // and says so; RebuildVocabulary() trains a current one. Throws std::invalid_argument for bad
  // options.
  Localizer(std::vector<MapPlace> nodes, std::shared_ptr<const perception::VocabularyDatabase> vocabulary,
            LocalizerOptions options = {});

  LocalizationResult Localize(const PlaceSignature& query) const;

  // Empty when the vocabulary indexes exactly the current nodes, else why not.
  std::string VocabularyProblem() const;
  bool vocabulary_current() const { return VocabularyProblem().empty(); }
  // Trains a new vocabulary on the nodes (BuildPlaceVocabulary); the caller may persist it.
  void RebuildVocabulary();
  std::shared_ptr<const perception::VocabularyDatabase> vocabulary() const { return vocabulary_; }

  const std::vector<MapPlace>& nodes() const { return nodes_; }
  const std::vector<std::string>& construction_warnings() const { return construction_warnings_; }
  const LocalizerOptions& options() const { return options_; }
  // Bytes per node held for matching (selected features, descriptors, indices) and the
  // vocabulary's share (documents' signatures and inverted files), averaged over the nodes.
  double MemoryBytesPerNode() const;

 private:
  NodeEvidence Verify(const IndexedPlace& query, int node, LocalizationTimings& timings) const;

  LocalizerOptions options_;
  std::vector<perception::DetectorKind> detectors_;
  std::vector<MapPlace> nodes_;                         // the selected detectors only
  std::vector<std::unique_ptr<IndexedPlace>> indexed_;  // null for a corrupt or not yet indexed node
  std::vector<bool> corrupt_;
  std::shared_ptr<const perception::VocabularyDatabase> vocabulary_;
  std::vector<std::string> construction_warnings_;
};

// The confidence formula of LocalizationResult.
double LocalizationConfidence(int inliers, int runner_up_inliers, double inlier_scale);

}  // namespace robotd::navigation
