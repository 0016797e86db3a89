// Localization timing (thesis Table 3.3 and the targets), CPU time on one core:
//   1. matching + verification per node (M+HA+HE, 4-point + reciprocal);
//   2. one localization against 100 nodes, re-ranked (top 5) vs exhaustive, in the same run, with
//      how often both give the same answer and how often each names a node nearest the query
//      (positions from the cache's file names: world_x_y_...);
//   3. one localization against a 10,000-node synthetic map with re-ranking;
//   4. memory per node.
// Nodes are real rendered panoramas: the signatures evaluate_localization caches
// (`evaluate_localization sim` first). The 10,000-node map reuses them: each synthetic node is a
// contiguous window of one cached signature's rows (sharing its memory), so every node is a
// distinct document for the vocabulary tree while memory stays that of the cached panoramas.
//   bench_localization [CACHE_DIR=build/localization_cache] [QUERIES=20]
#include "navigation/localization.h"

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "tools/evaluate_localization/sim_panoramas.h"

namespace {

using namespace robotd;

// Where a cached panorama was rendered, from its file name (world_x_y_yaw_...).
struct Place {
  std::string world;
  double x_m = 0, y_m = 0;
};

Place PlaceOfFile(const std::filesystem::path& file) {
  Place place;
  std::string name = file.filename().string();
  std::vector<std::string> parts;
  for (size_t start = 0, end; start <= name.size(); start = end + 1) {
    end = name.find('_', start);
    if (end == std::string::npos) end = name.size();
    parts.push_back(name.substr(start, end - start));
  }
  if (parts.size() >= 3) {
    place.world = parts[0];
    place.x_m = std::atof(parts[1].c_str());
    place.y_m = std::atof(parts[2].c_str());
  }
  return place;
}

double CpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

navigation::PlaceSignature Window(const navigation::PlaceSignature& base, int from, int count) {
  navigation::PlaceSignature window = base;
  window.features.assign(base.features.begin() + from, base.features.begin() + from + count);
  window.descriptors = base.descriptors.rowRange(from, from + count);  // shares the rows
  return window;
}

}  // namespace

int main(int argc, char** argv) {
  const std::filesystem::path cache = argc > 1 ? argv[1] : "build/localization_cache";
  const size_t query_count = argc > 2 ? static_cast<size_t>(std::max(1, std::atoi(argv[2]))) : 20;
  std::vector<std::filesystem::path> files;
  if (std::filesystem::is_directory(cache)) {
    for (const auto& entry : std::filesystem::directory_iterator(cache)) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  std::vector<navigation::PlaceSignature> panoramas;
  std::vector<Place> places;
  for (const auto& file : files) {
    navigation::PlaceSignature s;
    if (tools::evaluate_localization::ReadSignature(file, &s) && s.size() > 200) {
      panoramas.push_back(std::move(s));
      places.push_back(PlaceOfFile(file));
    }
  }
  if (panoramas.size() < 110) {
    std::fprintf(
        stderr,
        "bench_localization: needs >= 110 cached panoramas in %s (run evaluate_localization sim), has %zu\n",
        cache.c_str(), panoramas.size());
    return 1;
  }
  // 100 nodes, every other panorama; the queries are the ones in between.
  std::vector<navigation::MapPlace> nodes;
  std::vector<Place> node_places;
  std::vector<navigation::PlaceSignature> queries;
  std::vector<Place> query_places;
  for (size_t i = 0; i < panoramas.size(); ++i) {
    if (i % 2 == 0 && nodes.size() < 100) {
      nodes.push_back({"n" + std::to_string(nodes.size()), panoramas[i]});
      node_places.push_back(places[i]);
    } else if (queries.size() < query_count) {
      queries.push_back(panoramas[i]);
      query_places.push_back(places[i]);
    }
  }
  // Right: a node of the query's world no more than 5 cm farther than the nearest one.
  auto right = [&](size_t query, int node) {
    if (node < 0 || static_cast<size_t>(node) >= node_places.size()) return false;
    if (node_places[static_cast<size_t>(node)].world != query_places[query].world) return false;
    auto distance = [&](size_t n) {
      return std::hypot(node_places[n].x_m - query_places[query].x_m,
                        node_places[n].y_m - query_places[query].y_m);
    };
    double nearest = 1e9;
    for (size_t n = 0; n < node_places.size(); ++n)
      if (node_places[n].world == query_places[query].world) nearest = std::min(nearest, distance(n));
    return distance(static_cast<size_t>(node)) <= nearest + 0.05;
  };
  double features = 0;
  for (const auto& n : nodes) features += static_cast<double>(n.signature.size());
  std::printf("%zu nodes (%.0f features each on average, M+HA+HE), %zu queries; CPU seconds, one thread\n\n",
              nodes.size(), features / static_cast<double>(nodes.size()), queries.size());

  navigation::LocalizerOptions options;
  options.mode = navigation::VerificationMode::kExhaustive;
  double t0 = CpuSeconds();
  navigation::Localizer exhaustive(nodes, nullptr, options);
  const double index_s = CpuSeconds() - t0;
  t0 = CpuSeconds();
  exhaustive.RebuildVocabulary();
  const double train_s = CpuSeconds() - t0;
  options.mode = navigation::VerificationMode::kTopK;
  const navigation::Localizer reranked(nodes, exhaustive.vocabulary(), options);

  double exhaustive_s = 0, reranked_s = 0, match_s = 0, ransac_s = 0, rerank_s = 0;
  int agree = 0, exhaustive_right = 0, reranked_right = 0;
  for (size_t qi = 0; qi < queries.size(); ++qi) {
    const auto& q = queries[qi];
    t0 = CpuSeconds();
    const auto a = exhaustive.Localize(q);
    exhaustive_s += CpuSeconds() - t0;
    match_s += a.timings.matching_s;
    ransac_s += a.timings.verification_s;
    t0 = CpuSeconds();
    const auto b = reranked.Localize(q);
    reranked_s += CpuSeconds() - t0;
    rerank_s += b.timings.reranking_s;
    agree += a.node == b.node;
    exhaustive_right += right(qi, a.node);
    reranked_right += right(qi, b.node);
  }
  const double nq = static_cast<double>(queries.size());
  const double nn = static_cast<double>(nodes.size());
  std::printf("| measure | value |\n|---|---|\n");
  std::printf("| indexing 100 nodes (kd-forests) | %.2f s |\n", index_s);
  std::printf("| training the vocabulary tree (10x4) on 100 nodes | %.1f s |\n", train_s);
  std::printf("| matching per node (wall) | %.2f ms |\n", 1000 * match_s / nq / nn);
  std::printf("| RANSAC per node (wall) | %.2f ms |\n", 1000 * ransac_s / nq / nn);
  std::printf("| localization, 100 nodes, exhaustive | %.3f s |\n", exhaustive_s / nq);
  std::printf("| localization, 100 nodes, VT re-ranked top-%d | %.3f s (re-ranking %.1f ms wall) |\n",
              options.top_k, reranked_s / nq, 1000 * rerank_s / nq);
  std::printf("| same node as exhaustive | %d / %zu |\n", agree, queries.size());
  std::printf("| nearest node named: exhaustive / re-ranked | %d / %d of %zu |\n", exhaustive_right,
              reranked_right, queries.size());
  std::printf("| memory per node | %.0f kB |\n", reranked.MemoryBytesPerNode() / 1024);

  // 10,000 nodes: windows of 30% of each of the 100 base nodes' rows at 100 offsets.
  std::vector<navigation::MapPlace> big;
  big.reserve(10000);
  for (int copy = 0; copy < 100; ++copy) {
    for (size_t i = 0; i < nodes.size(); ++i) {
      const auto& base = nodes[i].signature;
      const int count = static_cast<int>(0.3 * static_cast<double>(base.size()));
      const int from =
          static_cast<int>((static_cast<size_t>(copy) * (base.size() - static_cast<size_t>(count))) / 100);
      big.push_back({"s" + std::to_string(copy) + "_" + std::to_string(i), Window(base, from, count)});
    }
  }
  t0 = CpuSeconds();
  auto big_vocabulary_options = options.vocabulary;
  const auto big_vocabulary = navigation::BuildPlaceVocabulary(big, big_vocabulary_options);
  const double big_train_s = CpuSeconds() - t0;
  t0 = CpuSeconds();
  navigation::LocalizerOptions big_options = options;
  big_options.index_nodes_up_front = false;  // kd-forests of the verified nodes only
  const navigation::Localizer big_localizer(big, big_vocabulary, big_options);
  const double big_index_s = CpuSeconds() - t0;
  double big_s = 0, big_rerank_s = 0;
  for (const auto& q : queries) {
    t0 = CpuSeconds();
    const auto r = big_localizer.Localize(q);
    big_s += CpuSeconds() - t0;
    big_rerank_s += r.timings.reranking_s;
  }
  std::printf("| 10,000-node map: vocabulary training + indexing documents | %.1f s |\n", big_train_s);
  std::printf("| 10,000-node map: building the localizer (no kd-forests up front) | %.1f s |\n", big_index_s);
  std::printf("| localization, 10,000 nodes, VT re-ranked top-%d | %.3f s (re-ranking %.1f ms wall) |\n",
              options.top_k, big_s / nq, 1000 * big_rerank_s / nq);
  std::printf("| memory per node, 10,000-node map (rows shared with the 100 base nodes) | %.0f kB |\n",
              big_localizer.MemoryBytesPerNode() / 1024);
  return 0;
}
