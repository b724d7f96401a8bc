// algorithms/nn/normalizer.h — running mean/std normaliser, as baselines' her/normalizer.py.
// Totals start at sum = 0, sumsq = 0, count = 1 (TF ones-initialised count): one phantom zero
// sample. Update() adds samples to pending (per-worker "local") sums; RecomputeStats() folds the
// pending sums into the totals and refreshes
//   mean = sum/count,  std = sqrt(max(eps², sumsq/count − mean²)),
// and Normalize gives clip((v − mean)/std, ±clip). Workers: the reference MPI-averages the
// workers' pending sums before folding them in (sum/size of sums and counts): Merge() adds
// another normaliser's pending sums, ScalePending(1/W) turns that sum into the average.
// Deviation: sums are kept in double (the reference uses float32, which loses precision over
// millions of samples); mean and std are float32 as in the reference.
#pragma once

#include <Eigen/Core>

#include "engine/core/state_archive.h"

namespace im3hrl::algorithms::nn {

struct NormalizerConfig {
  double eps = 0.01;  // std floor (reference norm_eps)
  double clip = 5.0;  // output range (reference norm_clip)
};

class RunningNormalizer {
 public:
  RunningNormalizer() = default;
  RunningNormalizer(int size, NormalizerConfig config);

  int size() const { return static_cast<int>(mean_.size()); }

  // Adds the columns of v (size × n) to the pending sums; mean/std change only on RecomputeStats.
  void Update(const Eigen::Ref<const Eigen::MatrixXf>& v);
  void Merge(const RunningNormalizer& other);  // pending += other's pending
  void ScalePending(double factor);            // pending sums and count *= factor
  void RecomputeStats();

  // out = clip((v − mean)/std, ±clip); out may be v itself. Shapes (size × n).
  void Normalize(const Eigen::Ref<const Eigen::MatrixXf>& v, Eigen::Ref<Eigen::MatrixXf> out) const;
  void NormalizeOne(const float* v, float* out) const;  // one sample of size() floats

  const Eigen::VectorXf& mean() const { return mean_; }
  const Eigen::VectorXf& stddev() const { return std_; }
  double count() const { return count_; }
  const Eigen::VectorXd& sum() const { return sum_; }
  const Eigen::VectorXd& sumsq() const { return sumsq_; }
  double pending_count() const { return pending_count_; }

  void Archive(engine::StateArchive& a);  // everything above and the config, bit-exact

 private:
  NormalizerConfig config_;
  Eigen::VectorXd sum_, sumsq_;
  double count_ = 1.0;
  Eigen::VectorXd pending_sum_, pending_sumsq_;
  double pending_count_ = 0.0;
  Eigen::VectorXf mean_, std_;
};

}  // namespace im3hrl::algorithms::nn
