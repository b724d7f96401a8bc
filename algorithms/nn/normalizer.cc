#include "algorithms/nn/normalizer.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "engine/core/check.h"
#include "engine/results/hdf5_util.h"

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

void RunningNormalizer::Save(hid_t group) const {
  namespace h5 = engine::h5;
  h5::WriteDoubles(group, "sum", sum_.data(), static_cast<size_t>(sum_.size()));
  h5::WriteDoubles(group, "sumsq", sumsq_.data(), static_cast<size_t>(sumsq_.size()));
  h5::WriteDoubles(group, "pending_sum", pending_sum_.data(), static_cast<size_t>(size()));
  h5::WriteDoubles(group, "pending_sumsq", pending_sumsq_.data(), static_cast<size_t>(size()));
  h5::WriteFloats(group, "mean", mean_.data(), static_cast<size_t>(size()));
  h5::WriteFloats(group, "std", std_.data(), static_cast<size_t>(size()));
  h5::WriteAttribute(group, "count", count_);
  h5::WriteAttribute(group, "pending_count", pending_count_);
  h5::WriteAttribute(group, "eps", config_.eps);
  h5::WriteAttribute(group, "clip", config_.clip);
}

void RunningNormalizer::Load(hid_t group) {
  namespace h5 = engine::h5;
  auto read_doubles = [&](const char* name, Eigen::VectorXd& into) {
    const std::vector<double> values = h5::ReadDoubles(group, name);
    if (static_cast<int>(values.size()) != size()) {
      throw engine::InputError(std::string("saved normaliser ") + name + " has " +
                               std::to_string(values.size()) + " entries, expected " +
                               std::to_string(size()));
    }
    into = Eigen::Map<const Eigen::VectorXd>(values.data(), size());
  };
  auto read_floats = [&](const char* name, Eigen::VectorXf& into) {
    const std::vector<float> values = h5::ReadFloats(group, name);
    if (static_cast<int>(values.size()) != size()) {
      throw engine::InputError(std::string("saved normaliser ") + name + " has the wrong size");
    }
    into = Eigen::Map<const Eigen::VectorXf>(values.data(), size());
  };
  read_doubles("sum", sum_);
  read_doubles("sumsq", sumsq_);
  read_doubles("pending_sum", pending_sum_);
  read_doubles("pending_sumsq", pending_sumsq_);
  // mean/std are stored, not recomputed: between Update and RecomputeStats they lag the sums.
  read_floats("mean", mean_);
  read_floats("std", std_);
  count_ = h5::ReadDoubleAttribute(group, "count");
  pending_count_ = h5::ReadDoubleAttribute(group, "pending_count");
  config_.eps = h5::ReadDoubleAttribute(group, "eps");
  config_.clip = h5::ReadDoubleAttribute(group, "clip");
}

}  // namespace im3hrl::algorithms::nn
