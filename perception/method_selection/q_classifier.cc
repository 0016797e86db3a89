#include "perception/method_selection/q_classifier.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>

#include "core/options_check.h"

namespace robotd::perception {

void QLearningOptions::Check() const {
  OptionsCheck("QLearningOptions")
      .That(alpha > 0 && alpha <= 1, "alpha", "must be in (0, 1], got " + FormatOptionNumber(alpha))
      .That(gamma >= 0 && gamma < 1, "gamma", "must be in [0, 1), got " + FormatOptionNumber(gamma))
      .Positive("reward", reward)
      .AtLeast("initial_q", initial_q, 0)
      .Positive("tolerance", tolerance)
      .AtLeast("max_epochs", max_epochs, 1)
      .AtLeast("episode_length", episode_length, 0);
}

QClassifier::QClassifier(std::vector<int> bins, int default_class)
    : bins_(std::move(bins)), default_class_(default_class) {
  if (bins_.size() < 2 || bins_.size() > 3)
    throw std::invalid_argument("QClassifier: the grid needs 2 or 3 axes, got " +
                                std::to_string(bins_.size()));
  for (int b : bins_)
    if (b < 2 || b > 256)
      throw std::invalid_argument("QClassifier: bins per axis must be in [2, 256], got " + std::to_string(b));
  if (default_class_ != 0 && default_class_ != 1)
    throw std::invalid_argument("QClassifier: default_class must be 0 or 1");
  strides_.assign(bins_.size(), 1);
  for (int axis = static_cast<int>(bins_.size()) - 2; axis >= 0; --axis)
    strides_[axis] = strides_[axis + 1] * bins_[axis + 1];
  cell_count_ = strides_[0] * bins_[0];
  std::vector<int> neighbors(static_cast<size_t>(cell_count_) * action_count());
  for (int cell = 0; cell < cell_count_; ++cell)
    for (int action = 0; action < action_count(); ++action)
      neighbors[static_cast<size_t>(cell) * action_count() + action] = Neighbor(cell, action);
  neighbors_ = std::move(neighbors);
  q_.assign(static_cast<size_t>(2) * cell_count_ * action_count(), 0.0);
  reward_sign_.assign(static_cast<size_t>(2) * cell_count_, 0);
}

int QClassifier::CellOf(const std::vector<int>& coordinates) const {
  int cell = 0;
  for (size_t axis = 0; axis < bins_.size(); ++axis)
    cell += std::clamp(coordinates[axis], 0, bins_[axis] - 1) * strides_[axis];
  return cell;
}

std::vector<int> QClassifier::CoordinatesOf(int cell) const {
  std::vector<int> coordinates(bins_.size());
  for (size_t axis = 0; axis < bins_.size(); ++axis) {
    coordinates[axis] = cell / strides_[axis];
    cell %= strides_[axis];
  }
  return coordinates;
}

int QClassifier::Neighbor(int cell, int action) const {
  if (!neighbors_.empty()) return neighbors_[static_cast<size_t>(cell) * action_count() + action];
  const int axis = action / 2;
  const int step = action % 2 == 0 ? -1 : 1;
  const int coordinate = (cell / strides_[axis]) % bins_[axis] + step;
  if (coordinate < 0 || coordinate >= bins_[axis]) return -1;
  return cell + step * strides_[axis];
}

double QClassifier::MaxQ(int layer, int cell) const {
  double best = -std::numeric_limits<double>::infinity();
  for (int action = 0; action < action_count(); ++action)
    if (Neighbor(cell, action) >= 0) best = std::max(best, Q(layer, cell, action));
  return best;
}

QTrainingReport QClassifier::Train(const std::vector<ClassSample>& samples, const QLearningOptions& options,
                                   double class1_weight) {
  options.Check();
  if (!(class1_weight > 0)) throw std::invalid_argument("QClassifier::Train: class1_weight must be > 0");
  class1_weight_ = class1_weight;
  reward_ = options.reward;
  gamma_ = options.gamma;
  // The reinforcement table (Fig. 7.5): a cell's majority class pays in its layer, costs in the other.
  std::vector<int> votes(cell_count_, 0);  // (# class 1) - (# class 0)
  for (const ClassSample& sample : samples) {
    if (sample.cell < 0 || sample.cell >= cell_count_ || (sample.label != 0 && sample.label != 1))
      throw std::invalid_argument("QClassifier::Train: sample out of range (cell " +
                                  std::to_string(sample.cell) + ", label " + std::to_string(sample.label) +
                                  ")");
    votes[sample.cell] += sample.label == 1 ? 1 : -1;
  }
  for (int cell = 0; cell < cell_count_; ++cell) {
    const int8_t sign1 = votes[cell] > 0 ? 1 : votes[cell] < 0 ? -1 : 0;
    reward_sign_[cell] = static_cast<int8_t>(-sign1);  // layer 0
    reward_sign_[cell_count_ + cell] = sign1;          // layer 1
  }
  QTrainingReport report;
  std::mt19937_64 random(options.seed);
  const auto uniform = [&random](uint64_t n) { return static_cast<int>(random() % n); };
  for (double& q : q_) q = options.initial_q * (static_cast<double>(random() >> 11) * 0x1.0p-53);
  if (samples.empty()) {
    std::fill(q_.begin(), q_.end(), 0.0);
    report.converged = true;
    return report;
  }
  // Valid (state, action) pairs: an epoch visits each about once (a random walk on the grid visits
  // a cell in proportion to its number of moves, and picks each move with 1 / that number).
  uint64_t valid_pairs = 0;
  for (int cell = 0; cell < cell_count_; ++cell)
    for (int action = 0; action < action_count(); ++action) valid_pairs += Neighbor(cell, action) >= 0;
  valid_pairs *= 2;
  const int episode_length = options.episode_length > 0 ? options.episode_length
                                                        : 4 * std::accumulate(bins_.begin(), bins_.end(), 0);
  std::vector<double> max_q(static_cast<size_t>(2) * cell_count_);
  for (int l = 0; l < 2; ++l)
    for (int c = 0; c < cell_count_; ++c) max_q[static_cast<size_t>(l) * cell_count_ + c] = MaxQ(l, c);
  int layer = 0, cell = 0, steps = 0;
  for (report.epochs = 1; report.epochs <= options.max_epochs; ++report.epochs) {
    double max_delta = 0;
    for (uint64_t u = 0; u < valid_pairs; ++u) {
      if (steps == 0) {  // a new episode at a random state
        layer = uniform(2);
        cell = uniform(static_cast<uint64_t>(cell_count_));
      }
      int action, next;
      do {
        action = uniform(static_cast<uint64_t>(action_count()));
        next = Neighbor(cell, action);
      } while (next < 0);
      double& q = Q(layer, cell, action);
      const double delta =
          options.alpha * (Reward(layer, next) + options.gamma * MaxQ(layer, next) - q);  // eq. 7.3
      q += delta;
      max_delta = std::max(max_delta, std::abs(delta));
      cell = next;
      steps = (steps + 1) % episode_length;
    }
    report.updates += valid_pairs;
    report.last_max_delta = max_delta;
    if (max_delta < options.tolerance) {
      report.converged = true;
      break;
    }
  }
  report.epochs = std::min(report.epochs, options.max_epochs);
  return report;
}

double QClassifier::ArrivalValue(int cell, int label) const {
  return Reward(label, cell) + gamma_ * MaxQ(label, cell);
}

int QClassifier::Classify(int cell) const {
  const double value0 = ArrivalValue(cell, 0), value1 = class1_weight_ * ArrivalValue(cell, 1);
  if (std::abs(value0 - value1) < 1e-12) return default_class_;
  return value1 > value0 ? 1 : 0;
}

QClassifier QClassifier::FromStored(std::vector<int> bins, int default_class, double reward, double gamma,
                                    double class1_weight, std::vector<double> q_values,
                                    std::vector<int8_t> reward_signs) {
  // The stored values must fill the grid the bins describe: checked before the grid is built, so
  // that a file claiming 256 x 256 x 256 bins with a few values costs nothing (the table fuzzer
  // found one taking over 30 s to allocate and fill).
  size_t cells = 1;
  for (int b : bins) cells *= static_cast<size_t>(std::clamp(b, 1, 256));
  const size_t expected_q = 2 * cells * 2 * bins.size();
  if (bins.size() >= 2 && bins.size() <= 3 && (q_values.size() != expected_q || reward_signs.size() != 2 * cells)) {
    throw std::invalid_argument("QClassifier: stored table has " + std::to_string(q_values.size()) +
                                " Q values and " + std::to_string(reward_signs.size()) +
                                " rewards, the grid needs " + std::to_string(expected_q) + " and " +
                                std::to_string(2 * cells));
  }
  QClassifier classifier(std::move(bins), default_class);  // checks the bins themselves
  if (!(reward > 0) || !(gamma >= 0 && gamma < 1) || !(class1_weight > 0 && class1_weight < 1e6))
    throw std::invalid_argument("QClassifier: stored reward, gamma or class weight out of range");
  for (double q : q_values)
    if (!std::isfinite(q)) throw std::invalid_argument("QClassifier: stored Q value is not finite");
  for (int8_t sign : reward_signs)
    if (sign < -1 || sign > 1) throw std::invalid_argument("QClassifier: stored reward sign out of range");
  classifier.reward_ = reward;
  classifier.gamma_ = gamma;
  classifier.class1_weight_ = class1_weight;
  classifier.q_ = std::move(q_values);
  classifier.reward_sign_ = std::move(reward_signs);
  return classifier;
}

}  // namespace robotd::perception
