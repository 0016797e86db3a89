#pragma once
// Reinforcement learning used as a classifier (thesis 7.3): one decision stage of the method
// selector. The state is a cell of a discretized attribute grid plus a classification (one of two
// "layers"); the actions are the thesis' "update actions", which move to one of the 2d
// neighbouring cells of the same layer (4-neighbours in 2-D, 6 in 3-D) and update Q(s, a) from the
// neighbour's value by Q-learning (eq. 7.3). Rewards come from labelled samples (Fig. 7.5): entering
// a cell whose samples are mostly of the layer's class pays +reward, of the other class -reward,
// an empty cell 0. Q-learning spreads the rewards over the grid (Fig. 7.2), so a cell without
// samples is classified by the labelled cells around it; the class of a cell is the layer with the
// higher value of arriving there, R(cell) + gamma max_a Q(cell, a).
//
// Training (the algorithm of 7.3): episodes start at a random state and take random update actions
// until the Q table converges. The criterion: an epoch is as many updates as there are valid
// state-action pairs; training stops after the first epoch whose largest |delta Q| is below
// `tolerance` (with alpha 0.1 that is a temporal-difference error below 10 x tolerance everywhere
// visited), or after max_epochs (then `converged` is false). Pure: no threads, seeded.
#include <cstdint>
#include <vector>

namespace robotd::perception {

struct QLearningOptions {
  double alpha = 0.1;    // learning rate of eq. 7.3; thesis 7.4
  double gamma = 0.9;    // discount factor of eq. 7.3; thesis 7.4
  double reward = 10;    // +reward / -reward for entering a labelled cell; thesis 7.4 (+10 / -10)
  double initial_q = 1;  // Q starts uniform in [0, initial_q); thesis 7.4: "randomly initiated"
  // An epoch's largest |delta Q| below this ends training (0.1% of the reward; ours).
  double tolerance = 0.01;
  int max_epochs = 20000;  // give up (converged = false) after this many epochs (ours)
  int episode_length = 0;  // random-walk steps before a random restart; 0: twice the grid's perimeter
  uint64_t seed = 1;       // of the initial Q values, the start states and the actions

  void Check() const;  // throws std::invalid_argument naming the field
};

// One labelled sample: a grid cell (QClassifier::CellOf) and its class, 0 or 1.
struct ClassSample {
  int cell = 0;
  int label = 0;
};

struct QTrainingReport {
  int epochs = 0;
  uint64_t updates = 0;
  bool converged = false;
  double last_max_delta = 0;  // largest |delta Q| of the last epoch
};

class QClassifier {
 public:
  QClassifier() = default;
  // An untrained classifier over a grid of `bins` cells per axis (2 or 3 axes, each >= 2 bins).
  explicit QClassifier(std::vector<int> bins, int default_class = 0);

  // Trains both layers on `samples` (cells in range, labels 0 or 1). A class without samples has
  // only penalties in its layer, so every cell goes to the other one; no sample at all leaves
  // every cell at default_class. `class1_weight` scales the rewards of layer 1 (> 1: class 1 wins
  // more of the cells between the samples, for when mistaking a class-1 sample costs more); since
  // each layer's values are linear in its rewards, it is applied where the layers are compared.
  QTrainingReport Train(const std::vector<ClassSample>& samples, const QLearningOptions& options,
                        double class1_weight = 1);

  // The learned class of a cell; default_class where both layers are equal (never reached).
  int Classify(int cell) const;
  // R(cell) + gamma max_a Q(cell, a) in the layer of `label`: the value of arriving at the cell
  // (before class1_weight).
  double ArrivalValue(int cell, int label) const;

  int CellOf(const std::vector<int>& coordinates) const;  // row-major, axis 0 slowest
  std::vector<int> CoordinatesOf(int cell) const;
  int cell_count() const { return cell_count_; }
  int action_count() const { return 2 * static_cast<int>(bins_.size()); }
  const std::vector<int>& bins() const { return bins_; }
  int default_class() const { return default_class_; }

  // The stored state (persistence, method_selector.h): Q per (layer, cell, action), the reward
  // sign per (layer, cell) and gamma.
  const std::vector<double>& q_values() const { return q_; }
  const std::vector<int8_t>& reward_signs() const { return reward_sign_; }
  double reward() const { return reward_; }
  double gamma() const { return gamma_; }
  double class1_weight() const { return class1_weight_; }
  // Rebuilds a trained classifier from the stored state; throws std::invalid_argument on sizes
  // that do not fit the grid.
  static QClassifier FromStored(std::vector<int> bins, int default_class, double reward, double gamma,
                                double class1_weight, std::vector<double> q_values,
                                std::vector<int8_t> reward_signs);

 private:
  int Neighbor(int cell, int action) const;  // -1 when the move leaves the grid
  double& Q(int layer, int cell, int action) {
    return q_[(static_cast<size_t>(layer) * cell_count_ + cell) * action_count() + action];
  }
  double Q(int layer, int cell, int action) const {
    return q_[(static_cast<size_t>(layer) * cell_count_ + cell) * action_count() + action];
  }
  double MaxQ(int layer, int cell) const;
  double Reward(int layer, int cell) const {
    return reward_ * reward_sign_[static_cast<size_t>(layer) * cell_count_ + cell];
  }

  std::vector<int> bins_;
  std::vector<int> strides_;
  int cell_count_ = 0;
  int default_class_ = 0;
  double reward_ = 10;
  double gamma_ = 0.9;
  double class1_weight_ = 1;
  std::vector<double> q_;            // (layer, cell, action)
  std::vector<int8_t> reward_sign_;  // (layer, cell): +1, -1, 0
  std::vector<int> neighbors_;       // (cell, action): the neighbour cell, -1 off the grid
};

}  // namespace robotd::perception
