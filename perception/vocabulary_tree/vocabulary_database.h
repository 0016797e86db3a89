#pragma once
// The documents (training images, or map nodes) indexed by a vocabulary tree, with the TF-IDF
// weights of eq. 6.2, normalized signatures (eq. 6.1) and inverted files, scored by eq. 6.3-6.5
// (thesis ch. 6). Query() is const and keeps no state, so one database can serve many callers.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <span>
#include <string>
#include <vector>

#include "perception/vocabulary_tree/vocabulary_tree.h"

namespace robotd::perception {

// Which nodes are words of a signature.
enum class SignatureWords : uint8_t {
  kAllNodes = 0,  // every node on each descriptor's path (Nister and Stewenius 2006, the thesis)
  kLeaves = 1,    // only the leaf: a flat bag of words of k^L words
};

// The norm of eq. 6.3; thesis Table 6.2: L1 gave 75.5% recall vs 70.9% for L2 (segmented ASL).
enum class SignatureNorm : uint8_t { kL1 = 1, kL2 = 2 };

// How document signatures are stored; thesis Table 6.1: uint8 is 8x smaller than double and
// faster, at a small recall cost on one of two datasets. uint8 entries are relative to each
// document's largest entry (value = entry * scale), so small entries keep their resolution.
enum class SignatureStorage : uint8_t { kFloat32 = 0, kUint8 = 1 };

// How a query is scored: through the inverted files (eq. 6.4/6.5, touches only documents that
// share a word) or by comparing with every document signature (the thesis' "base method").
enum class ScoringMethod { kInvertedFiles, kBruteForce };

struct WordCount {
  uint32_t word = 0;   // node id
  uint32_t count = 0;  // descriptors whose path passes through the node (n_i, m_i of eq. 6.1)
  bool operator==(const WordCount&) const = default;
};
// Sorted by word, no zero counts.
using WordHistogram = std::vector<WordCount>;

// The histogram of a bag of word ids (any order, repeats counted).
WordHistogram HistogramOfWords(std::vector<uint32_t> words);

struct VocabularyDatabaseOptions {
  SignatureWords words = SignatureWords::kAllNodes;       // thesis ch. 6 scores all nodes
  SignatureNorm norm = SignatureNorm::kL1;                // thesis Table 6.2: L1
  SignatureStorage storage = SignatureStorage::kFloat32;  // thesis Table 6.1 used uint8

  void Check() const;  // throws std::invalid_argument naming the field
};

struct ScoredDocument {
  uint32_t document = 0;
  double distance = 0;  // eq. 6.3: || q/|q| - d/|d| ||, in [0, 2] (L1) or [0, sqrt 2] (L2); lower is closer
};

struct DatabaseMemory {
  size_t signatures_bytes = 0;      // per-document signatures (brute-force scoring)
  size_t inverted_files_bytes = 0;  // inverted files (inverted-file scoring)
  size_t histograms_bytes = 0;      // raw word counts (kept to rebuild weights and to persist)
};

class VocabularyDatabase {
 public:
  VocabularyDatabase(std::shared_ptr<const VocabularyTree> tree, VocabularyDatabaseOptions options = {});

  // Word histogram of N x 128 descriptors (CV_8U or CV_32F) under the configured word set.
  WordHistogram CountWords(const cv::Mat& descriptors) const;
  // Word histogram from leaves already found with VocabularyTree::QuantizeToLeaves.
  WordHistogram CountWordsOfLeaves(std::span<const uint32_t> leaves) const;
  // Appends the words one descriptor that reached `leaf` contributes (its path, or the leaf).
  void AppendWordsOfLeaf(uint32_t leaf, std::vector<uint32_t>& words) const;

  // Adds a document with a class label ("book", "background", a map node name). The index is
  // stale until Build() is called again. Throws std::invalid_argument for a word outside the
  // tree or an unsorted histogram.
  uint32_t AddDocument(WordHistogram histogram, const std::string& label);
  uint32_t AddDocument(const cv::Mat& descriptors, const std::string& label);
  // Computes the weights (eq. 6.2), signatures and inverted files from the documents.
  void Build();
  // The same documents under another norm or signature storage, built (e.g. float32 vs uint8
  // signatures of one trained database). Throws std::invalid_argument when options.words
  // differs: the stored word counts are of this database's word set.
  VocabularyDatabase Reindexed(const VocabularyDatabaseOptions& options) const;
  bool built() const { return built_; }

  // The closest `max_results` documents (ties broken by lower id). Documents that share no word
  // with the query are not returned: their distance is the maximum and says nothing. An empty
  // result means the query has no weighted word. Throws std::logic_error before Build().
  std::vector<ScoredDocument> Query(const WordHistogram& query, size_t max_results,
                                    ScoringMethod method = ScoringMethod::kInvertedFiles) const;
  std::vector<ScoredDocument> Query(const cv::Mat& descriptors, size_t max_results,
                                    ScoringMethod method = ScoringMethod::kInvertedFiles) const;

  const VocabularyTree& tree() const { return *tree_; }
  std::shared_ptr<const VocabularyTree> shared_tree() const { return tree_; }
  const VocabularyDatabaseOptions& options() const { return options_; }
  size_t document_count() const { return document_class_.size(); }
  const std::vector<std::string>& classes() const { return class_names_; }
  uint32_t class_of(uint32_t document) const { return document_class_[document]; }
  const std::string& label_of(uint32_t document) const { return class_names_[document_class_[document]]; }
  // omega_i of eq. 6.2 (0 for a word no document has, so it never counts); valid after Build().
  double weight(uint32_t word) const { return weights_[word]; }
  DatabaseMemory memory() const;

  // Persistence in the robotd container, magic "RBDVTDBS": the documents' word counts and labels
  // plus the fingerprint of the tree; Read rebuilds the index and refuses another tree.
  void Write(const std::filesystem::path& path) const;
  static VocabularyDatabase Read(const std::filesystem::path& path,
                                 std::shared_ptr<const VocabularyTree> tree);

 private:
  struct Signature {
    std::vector<uint32_t> words;
    std::vector<float> values;  // normalized q_i (eq. 6.1 then / |q|)
    double norm_p = 0;          // sum |q_i|^p of the values
  };
  Signature MakeSignature(const WordHistogram& histogram) const;
  double StoredValue(uint32_t document, size_t entry) const;
  std::vector<ScoredDocument> QueryInvertedFiles(const Signature& query, size_t max_results) const;
  std::vector<ScoredDocument> QueryBruteForce(const Signature& query, size_t max_results) const;

  std::shared_ptr<const VocabularyTree> tree_;
  VocabularyDatabaseOptions options_;
  std::vector<std::string> class_names_;
  std::vector<uint32_t> document_class_;
  // Raw histograms of all documents, concatenated (CSR).
  std::vector<uint64_t> histogram_offsets_{0};
  std::vector<WordCount> histogram_entries_;

  bool built_ = false;
  std::vector<double> weights_;  // per node
  // Document signatures (CSR by document); one of the two value arrays is used.
  std::vector<uint64_t> signature_offsets_;
  std::vector<uint32_t> signature_words_;
  std::vector<float> signature_values_f32_;
  std::vector<uint8_t> signature_values_u8_;
  std::vector<float> document_scale_;    // uint8 storage: value = byte * scale
  std::vector<double> document_norm_p_;  // sum |d_i|^p of the stored (dequantized) values
  // Inverted files (CSR by word): the documents with a non-zero entry and that entry, stored a
  // second time so that scoring reads memory in sequence.
  std::vector<uint64_t> inverted_offsets_;
  std::vector<uint32_t> inverted_documents_;
  std::vector<float> inverted_values_f32_;
  std::vector<uint8_t> inverted_values_u8_;
};

}  // namespace robotd::perception
