#include "perception/vocabulary_tree/vocabulary_database.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>

#include "core/binary_format.h"
#include "core/options_check.h"

namespace robotd::perception {

namespace vocabulary_database_cc {

constexpr char kVocabularyDatabaseMagic[] = "RBDVTDBS";
constexpr uint32_t kVocabularyDatabaseFormatVersion = 1;

double PowerOfNorm(double value, SignatureNorm norm) {
  return norm == SignatureNorm::kL1 ? std::abs(value) : value * value;
}

// Turns sum |q_i - d_i|^p back into the distance of eq. 6.3.
double DistanceFromPower(double power, SignatureNorm norm) {
  power = std::max(0.0, power);  // rounding can take eq. 6.5 a hair below zero
  return norm == SignatureNorm::kL1 ? power : std::sqrt(power);
}

// Keeps the best `max_results` by (distance, id) and sorts them.
std::vector<ScoredDocument> Best(std::vector<ScoredDocument> scored, size_t max_results) {
  auto closer = [](const ScoredDocument& a, const ScoredDocument& b) {
    return a.distance < b.distance || (a.distance == b.distance && a.document < b.document);
  };
  if (scored.size() > max_results) {
    std::partial_sort(scored.begin(), scored.begin() + static_cast<std::ptrdiff_t>(max_results), scored.end(),
                      closer);
    scored.resize(max_results);
  } else {
    std::sort(scored.begin(), scored.end(), closer);
  }
  return scored;
}

}  // namespace vocabulary_database_cc

using namespace vocabulary_database_cc;

WordHistogram HistogramOfWords(std::vector<uint32_t> words) {
  std::sort(words.begin(), words.end());
  WordHistogram histogram;
  for (uint32_t word : words) {
    if (!histogram.empty() && histogram.back().word == word) {
      ++histogram.back().count;
    } else {
      histogram.push_back({word, 1});
    }
  }
  return histogram;
}

void VocabularyDatabaseOptions::Check() const {
  OptionsCheck("VocabularyDatabaseOptions")
      .That(words == SignatureWords::kAllNodes || words == SignatureWords::kLeaves, "words",
            "must be kAllNodes or kLeaves, got " + std::to_string(static_cast<int>(words)))
      .That(norm == SignatureNorm::kL1 || norm == SignatureNorm::kL2, "norm",
            "must be kL1 or kL2, got " + std::to_string(static_cast<int>(norm)))
      .That(storage == SignatureStorage::kFloat32 || storage == SignatureStorage::kUint8, "storage",
            "must be kFloat32 or kUint8, got " + std::to_string(static_cast<int>(storage)));
}

VocabularyDatabase::VocabularyDatabase(std::shared_ptr<const VocabularyTree> tree,
                                       VocabularyDatabaseOptions options)
    : tree_(std::move(tree)), options_(options) {
  options_.Check();
  if (tree_ == nullptr) throw std::invalid_argument("VocabularyDatabase: no vocabulary tree");
}

void VocabularyDatabase::AppendWordsOfLeaf(uint32_t leaf, std::vector<uint32_t>& words) const {
  if (options_.words == SignatureWords::kLeaves) {
    words.push_back(leaf);
  } else {
    tree_->AppendPath(leaf, words);
  }
}

WordHistogram VocabularyDatabase::CountWordsOfLeaves(std::span<const uint32_t> leaves) const {
  std::vector<uint32_t> words;
  words.reserve(leaves.size() * (options_.words == SignatureWords::kLeaves ? 1 : tree_->shape().depth));
  for (uint32_t leaf : leaves) AppendWordsOfLeaf(leaf, words);
  return HistogramOfWords(std::move(words));
}

WordHistogram VocabularyDatabase::CountWords(const cv::Mat& descriptors) const {
  const std::vector<uint32_t> leaves = tree_->QuantizeToLeaves(descriptors);
  return CountWordsOfLeaves(leaves);
}

uint32_t VocabularyDatabase::AddDocument(WordHistogram histogram, const std::string& label) {
  for (size_t i = 0; i < histogram.size(); ++i) {
    if (histogram[i].word >= tree_->node_count()) {
      throw std::invalid_argument("VocabularyDatabase::AddDocument: word " +
                                  std::to_string(histogram[i].word) + " is not a node of the tree (" +
                                  std::to_string(tree_->node_count()) + " nodes)");
    }
    if (histogram[i].count == 0 || (i > 0 && histogram[i].word <= histogram[i - 1].word)) {
      throw std::invalid_argument(
          "VocabularyDatabase::AddDocument: histogram must be sorted by word with "
          "non-zero counts (entry " +
          std::to_string(i) + ")");
    }
  }
  auto found = std::find(class_names_.begin(), class_names_.end(), label);
  if (found == class_names_.end()) {
    class_names_.push_back(label);
    found = class_names_.end() - 1;
  }
  document_class_.push_back(static_cast<uint32_t>(found - class_names_.begin()));
  histogram_entries_.insert(histogram_entries_.end(), histogram.begin(), histogram.end());
  histogram_offsets_.push_back(histogram_entries_.size());
  built_ = false;
  return static_cast<uint32_t>(document_class_.size() - 1);
}

uint32_t VocabularyDatabase::AddDocument(const cv::Mat& descriptors, const std::string& label) {
  return AddDocument(CountWords(descriptors), label);
}

VocabularyDatabase VocabularyDatabase::Reindexed(const VocabularyDatabaseOptions& options) const {
  options.Check();
  if (options.words != options_.words) {
    throw std::invalid_argument(
        "VocabularyDatabase::Reindexed: the word set (all nodes / leaves) cannot change: the documents' "
        "word counts are of this database's word set");
  }
  VocabularyDatabase copy(tree_, options);
  copy.class_names_ = class_names_;
  copy.document_class_ = document_class_;
  copy.histogram_offsets_ = histogram_offsets_;
  copy.histogram_entries_ = histogram_entries_;
  copy.Build();
  return copy;
}

VocabularyDatabase::Signature VocabularyDatabase::MakeSignature(const WordHistogram& histogram) const {
  Signature signature;
  double norm = 0;
  for (const WordCount& entry : histogram) {
    assert(entry.word < weights_.size());
    const double value = entry.count * weights_[entry.word];  // eq. 6.1
    if (value <= 0) continue;  // a word every document (or none) has carries no information
    signature.words.push_back(entry.word);
    signature.values.push_back(static_cast<float>(value));
    norm += PowerOfNorm(value, options_.norm);
  }
  if (norm <= 0) return signature;
  const double scale = options_.norm == SignatureNorm::kL1 ? 1.0 / norm : 1.0 / std::sqrt(norm);
  for (float& value : signature.values) {
    value = static_cast<float>(value * scale);
    signature.norm_p += PowerOfNorm(value, options_.norm);
  }
  return signature;
}

void VocabularyDatabase::Build() {
  const size_t documents = document_count();
  const size_t nodes = tree_->node_count();
  // eq. 6.2: omega_i = ln(N / N_i), N_i = documents with at least one descriptor through node i.
  std::vector<uint32_t> documents_with_word(nodes, 0);
  for (const WordCount& entry : histogram_entries_) ++documents_with_word[entry.word];
  weights_.assign(nodes, 0.0);
  for (size_t word = 0; word < nodes; ++word) {
    if (documents_with_word[word] > 0) {
      weights_[word] = std::log(static_cast<double>(documents) / documents_with_word[word]);
    }
  }

  const bool bytes = options_.storage == SignatureStorage::kUint8;
  signature_offsets_.assign(1, 0);
  signature_words_.clear();
  signature_values_f32_.clear();
  signature_values_u8_.clear();
  document_scale_.assign(documents, 1.0f);
  document_norm_p_.assign(documents, 0.0);
  std::vector<uint32_t> entries_per_word(nodes, 0);
  for (size_t d = 0; d < documents; ++d) {
    const WordHistogram histogram(
        histogram_entries_.begin() + static_cast<std::ptrdiff_t>(histogram_offsets_[d]),
        histogram_entries_.begin() + static_cast<std::ptrdiff_t>(histogram_offsets_[d + 1]));
    const Signature signature = MakeSignature(histogram);
    signature_words_.insert(signature_words_.end(), signature.words.begin(), signature.words.end());
    for (uint32_t word : signature.words) ++entries_per_word[word];
    if (bytes) {
      float largest = 0;
      for (float value : signature.values) largest = std::max(largest, value);
      const float scale = largest > 0 ? largest / 255.0f : 1.0f;
      document_scale_[d] = scale;
      double norm_p = 0;
      for (float value : signature.values) {
        // Entries that round to 0 are kept as 1: a word the document has must stay non-zero.
        const auto byte = static_cast<uint8_t>(std::clamp(std::lround(value / scale), 1L, 255L));
        signature_values_u8_.push_back(byte);
        norm_p += PowerOfNorm(byte * static_cast<double>(scale), options_.norm);
      }
      document_norm_p_[d] = norm_p;
    } else {
      signature_values_f32_.insert(signature_values_f32_.end(), signature.values.begin(),
                                   signature.values.end());
      document_norm_p_[d] = signature.norm_p;
    }
    signature_offsets_.push_back(signature_words_.size());
  }

  inverted_offsets_.assign(nodes + 1, 0);
  for (size_t word = 0; word < nodes; ++word)
    inverted_offsets_[word + 1] = inverted_offsets_[word] + entries_per_word[word];
  inverted_documents_.assign(signature_words_.size(), 0);
  inverted_values_f32_.assign(bytes ? 0 : signature_words_.size(), 0.0f);
  inverted_values_u8_.assign(bytes ? signature_words_.size() : 0, 0);
  std::vector<uint64_t> cursor(inverted_offsets_.begin(), inverted_offsets_.end() - 1);
  for (size_t d = 0; d < documents; ++d) {
    for (uint64_t e = signature_offsets_[d]; e < signature_offsets_[d + 1]; ++e) {
      const uint64_t at = cursor[signature_words_[e]]++;
      inverted_documents_[at] = static_cast<uint32_t>(d);
      if (bytes) {
        inverted_values_u8_[at] = signature_values_u8_[e];
      } else {
        inverted_values_f32_[at] = signature_values_f32_[e];
      }
    }
  }
  built_ = true;
}

double VocabularyDatabase::StoredValue(uint32_t document, size_t entry) const {
  return options_.storage == SignatureStorage::kUint8
             ? signature_values_u8_[entry] * static_cast<double>(document_scale_[document])
             : signature_values_f32_[entry];
}

std::vector<ScoredDocument> VocabularyDatabase::Query(const WordHistogram& query, size_t max_results,
                                                      ScoringMethod method) const {
  if (!built_) throw std::logic_error("VocabularyDatabase::Query before Build()");
  for (const WordCount& entry : query) {
    if (entry.word >= tree_->node_count()) {
      throw std::invalid_argument("VocabularyDatabase::Query: word " + std::to_string(entry.word) +
                                  " is not a node of the tree");
    }
  }
  const Signature signature = MakeSignature(query);
  if (signature.words.empty() || max_results == 0) return {};
  return method == ScoringMethod::kInvertedFiles ? QueryInvertedFiles(signature, max_results)
                                                 : QueryBruteForce(signature, max_results);
}

std::vector<ScoredDocument> VocabularyDatabase::Query(const cv::Mat& descriptors, size_t max_results,
                                                      ScoringMethod method) const {
  return Query(CountWords(descriptors), max_results, method);
}

std::vector<ScoredDocument> VocabularyDatabase::QueryInvertedFiles(const Signature& query,
                                                                   size_t max_results) const {
  // eq. 6.4: |q - d|_p^p = |q|_p^p + |d|_p^p + sum over shared words (|q_i - d_i|^p - |q_i|^p - |d_i|^p);
  // for L2 the bracket is -2 q_i d_i (eq. 6.5). Only documents in the query words' lists are touched.
  const size_t documents = document_count();
  std::vector<double> accumulated(documents, 0.0);
  std::vector<uint8_t> touched_flag(documents, 0);
  std::vector<uint32_t> touched;
  const bool bytes = options_.storage == SignatureStorage::kUint8;
  const bool l1 = options_.norm == SignatureNorm::kL1;
  for (size_t i = 0; i < query.words.size(); ++i) {
    const double q = query.values[i];
    const uint32_t word = query.words[i];
    for (uint64_t e = inverted_offsets_[word]; e < inverted_offsets_[word + 1]; ++e) {
      const uint32_t d = inverted_documents_[e];
      const double value = bytes ? inverted_values_u8_[e] * static_cast<double>(document_scale_[d])
                                 : static_cast<double>(inverted_values_f32_[e]);
      accumulated[d] += l1 ? std::abs(q - value) - q - value : -2.0 * q * value;
      if (!touched_flag[d]) {
        touched_flag[d] = 1;
        touched.push_back(d);
      }
    }
  }
  std::vector<ScoredDocument> scored;
  scored.reserve(touched.size());
  for (uint32_t d : touched) {
    const double power = query.norm_p + document_norm_p_[d] + accumulated[d];
    scored.push_back({d, DistanceFromPower(power, options_.norm)});
  }
  return Best(std::move(scored), max_results);
}

std::vector<ScoredDocument> VocabularyDatabase::QueryBruteForce(const Signature& query,
                                                                size_t max_results) const {
  // eq. 6.3 directly: merge the query with every document signature over the union of words.
  std::vector<ScoredDocument> scored;
  for (uint32_t d = 0; d < document_count(); ++d) {
    double power = 0;
    bool shared = false;
    size_t qi = 0;
    uint64_t e = signature_offsets_[d];
    const uint64_t end = signature_offsets_[d + 1];
    while (qi < query.words.size() || e < end) {
      if (e == end || (qi < query.words.size() && query.words[qi] < signature_words_[e])) {
        power += PowerOfNorm(query.values[qi++], options_.norm);
      } else if (qi == query.words.size() || signature_words_[e] < query.words[qi]) {
        power += PowerOfNorm(StoredValue(d, e++), options_.norm);
      } else {
        power += PowerOfNorm(query.values[qi++] - StoredValue(d, e++), options_.norm);
        shared = true;
      }
    }
    if (shared) scored.push_back({d, DistanceFromPower(power, options_.norm)});
  }
  return Best(std::move(scored), max_results);
}

DatabaseMemory VocabularyDatabase::memory() const {
  DatabaseMemory memory;
  memory.signatures_bytes = signature_offsets_.size() * sizeof(uint64_t) +
                            signature_words_.size() * sizeof(uint32_t) +
                            signature_values_f32_.size() * sizeof(float) + signature_values_u8_.size() +
                            document_scale_.size() * sizeof(float) + document_norm_p_.size() * sizeof(double);
  memory.inverted_files_bytes = inverted_offsets_.size() * sizeof(uint64_t) +
                                inverted_documents_.size() * sizeof(uint32_t) +
                                inverted_values_f32_.size() * sizeof(float) + inverted_values_u8_.size();
  memory.histograms_bytes =
      histogram_offsets_.size() * sizeof(uint64_t) + histogram_entries_.size() * sizeof(WordCount);
  return memory;
}

void VocabularyDatabase::Write(const std::filesystem::path& path) const {
  BinaryWriter writer;
  writer.Put<uint32_t>(tree_->fingerprint());
  writer.Put<uint64_t>(tree_->node_count());
  writer.Put<uint8_t>(static_cast<uint8_t>(options_.words));
  writer.Put<uint8_t>(static_cast<uint8_t>(options_.norm));
  writer.Put<uint8_t>(static_cast<uint8_t>(options_.storage));
  writer.Put<uint64_t>(class_names_.size());
  for (const std::string& name : class_names_) writer.PutString(name);
  writer.PutVector(document_class_);
  writer.PutVector(histogram_offsets_);
  writer.PutVector(histogram_entries_);
  WriteContainer(path, std::string_view(kVocabularyDatabaseMagic, 8), kVocabularyDatabaseFormatVersion,
                 writer.bytes());
}

VocabularyDatabase VocabularyDatabase::Read(const std::filesystem::path& path,
                                            std::shared_ptr<const VocabularyTree> tree) {
  const std::string payload =
      ReadContainer(path, std::string_view(kVocabularyDatabaseMagic, 8), {kVocabularyDatabaseFormatVersion});
  BinaryReader reader(payload, path.string());
  const uint32_t fingerprint = reader.Get<uint32_t>();
  const uint64_t nodes = reader.Get<uint64_t>();
  if (tree == nullptr || fingerprint != tree->fingerprint() || nodes != tree->node_count()) {
    throw FileError(path.string() + ": database was built for another vocabulary tree");
  }
  VocabularyDatabaseOptions options;
  const uint8_t words = reader.Get<uint8_t>();
  const uint8_t norm = reader.Get<uint8_t>();
  const uint8_t storage = reader.Get<uint8_t>();
  if (words > 1 || norm < 1 || norm > 2 || storage > 1) reader.Fail("unknown signature options");
  options.words = static_cast<SignatureWords>(words);
  options.norm = static_cast<SignatureNorm>(norm);
  options.storage = static_cast<SignatureStorage>(storage);
  VocabularyDatabase database(std::move(tree), options);
  const uint64_t classes = reader.Get<uint64_t>();
  if (classes > reader.remaining() / sizeof(uint64_t)) reader.Fail("class count exceeds file size");
  for (uint64_t c = 0; c < classes; ++c) database.class_names_.push_back(reader.GetString());
  database.document_class_ = reader.GetVector<uint32_t>();
  database.histogram_offsets_ = reader.GetVector<uint64_t>();
  database.histogram_entries_ = reader.GetVector<WordCount>();
  if (reader.remaining() != 0) reader.Fail(std::to_string(reader.remaining()) + " trailing bytes");
  // Nothing is trusted half: offsets must be monotone and in range, words inside the tree.
  const auto& offsets = database.histogram_offsets_;
  if (offsets.size() != database.document_class_.size() + 1 || offsets.front() != 0 ||
      offsets.back() != database.histogram_entries_.size()) {
    reader.Fail("document offsets do not match the word counts");
  }
  // All of them first: a later offset that falls back would leave an earlier document's range
  // past the end of the entries (the database fuzzer found [0, 4, 0] over no entries).
  for (size_t d = 0; d + 1 < offsets.size(); ++d) {
    if (offsets[d] > offsets[d + 1]) reader.Fail("document offsets are not monotone");
  }
  for (size_t d = 0; d < database.document_class_.size(); ++d) {
    if (database.document_class_[d] >= classes)
      reader.Fail("document " + std::to_string(d) + " has no class");
    for (uint64_t e = offsets[d]; e < offsets[d + 1]; ++e) {
      const WordCount& entry = database.histogram_entries_[e];
      if (entry.word >= nodes || entry.count == 0 ||
          (e > offsets[d] && entry.word <= database.histogram_entries_[e - 1].word)) {
        reader.Fail("document " + std::to_string(d) + " has an invalid word histogram");
      }
    }
  }
  database.Build();
  return database;
}

}  // namespace robotd::perception
