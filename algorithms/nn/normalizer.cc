#include "algorithms/nn/normalizer.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "engine/core/check.h"

namespace im3hrl::algorithms::nn {

RunningNormalizer::RunningNormalizer(int size, NormalizerConfig config)
    : config_(config),
      sum_(Eigen::VectorXd::Zero(size)),
      sumsq_(Eigen::VectorXd::Zero(size)),
      pending_sum_(Eigen::VectorXd::Zero(size)),
      pending_sumsq_(Eigen::VectorXd::Zero(size)),
      mean_(Eigen::VectorXf::Zero(size)),
      std_(Eigen::VectorXf::Ones(size)) {
  IM3HRL_DEMAND(size >= 0 && config.eps > 0 && config.clip > 0,
                "normaliser size " << size << ", eps " << config.eps << ", clip " << config.clip);
  // The reference's tf variables start at mean 0, std 1 until the first recompute.
}

void RunningNormalizer::Update(const Eigen::Ref<const Eigen::MatrixXf>& v) {
  IM3HRL_DEMAND(v.rows() == size(), "normaliser of size " << size() << " got " << v.rows());
  for (Eigen::Index j = 0; j < v.cols(); ++j) {
    const auto x = v.col(j).cast<double>();
    pending_sum_ += x;
    pending_sumsq_ += x.cwiseProduct(x);
  }
  pending_count_ += static_cast<double>(v.cols());
}

void RunningNormalizer::Merge(const RunningNormalizer& other) {
  IM3HRL_DEMAND(other.size() == size(),
                "merging normalisers of sizes " << size() << " and " << other.size());
  pending_sum_ += other.pending_sum_;
  pending_sumsq_ += other.pending_sumsq_;
  pending_count_ += other.pending_count_;
}

void RunningNormalizer::ScalePending(double factor) {
  pending_sum_ *= factor;
  pending_sumsq_ *= factor;
  pending_count_ *= factor;
}

void RunningNormalizer::RecomputeStats() {
  sum_ += pending_sum_;
  sumsq_ += pending_sumsq_;
  count_ += pending_count_;
  pending_sum_.setZero();
  pending_sumsq_.setZero();
  pending_count_ = 0.0;
  const double eps_squared = config_.eps * config_.eps;
  for (int i = 0; i < size(); ++i) {
    const double mean = sum_[i] / count_;
    mean_[i] = static_cast<float>(mean);
    std_[i] =
        static_cast<float>(std::sqrt(std::max(eps_squared, sumsq_[i] / count_ - mean * mean)));
  }
}

void RunningNormalizer::Normalize(const Eigen::Ref<const Eigen::MatrixXf>& v,
                                  Eigen::Ref<Eigen::MatrixXf> out) const {
  IM3HRL_DEMAND(v.rows() == size() && out.rows() == size() && out.cols() == v.cols(),
                "normalising " << v.rows() << "x" << v.cols() << " into " << out.rows() << "x"
                               << out.cols() << " with size " << size());
  const float clip = static_cast<float>(config_.clip);
  for (Eigen::Index j = 0; j < v.cols(); ++j) {
    // Division, not multiplication by 1/std, to round as the reference does.
    out.col(j).array() = ((v.col(j).array() - mean_.array()) / std_.array()).max(-clip).min(clip);
  }
}

void RunningNormalizer::NormalizeOne(const float* v, float* out) const {
  Normalize(Eigen::Map<const Eigen::MatrixXf>(v, size(), 1),
            Eigen::Map<Eigen::MatrixXf>(out, size(), 1));
}

void RunningNormalizer::Archive(engine::StateArchive& a) {
  a.Array("sum", sum_);
  a.Array("sumsq", sumsq_);
  a.Array("pending_sum", pending_sum_);
  a.Array("pending_sumsq", pending_sumsq_);
  // mean/std are stored, not recomputed: between Update and RecomputeStats they lag the sums.
  a.Array("mean", mean_);
  a.Array("std", std_);
  a.Value("count", count_);
  a.Value("pending_count", pending_count_);
  a.Value("eps", config_.eps);
  a.Value("clip", config_.clip);
}

}  // namespace im3hrl::algorithms::nn
