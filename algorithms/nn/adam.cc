#include "algorithms/nn/adam.h"

#include <cmath>
#include <string>
#include <vector>

#include "engine/core/check.h"
#include "engine/core/parallel_for.h"
#include "engine/results/hdf5_util.h"

namespace im3hrl::algorithms::nn {

Adam::Adam(Eigen::Index size, AdamConfig config)
    : config_(config), m_(Eigen::VectorXf::Zero(size)), v_(Eigen::VectorXf::Zero(size)) {}

void Adam::Step(Eigen::Ref<Eigen::VectorXf> params, const Eigen::Ref<const Eigen::VectorXf>& grads,
                int threads) {
  IM3HRL_DEMAND(params.size() == m_.size() && grads.size() == m_.size(),
                "Adam of size " << m_.size() << " got params " << params.size() << ", grads "
                                << grads.size());
  ++steps_;
  const double t = static_cast<double>(steps_);
  const float lr_t =
      static_cast<float>(config_.learning_rate * std::sqrt(1.0 - std::pow(config_.beta2, t)) /
                         (1.0 - std::pow(config_.beta1, t)));
  const float beta1 = static_cast<float>(config_.beta1);
  const float beta2 = static_cast<float>(config_.beta2);
  const float one_minus_beta1 = static_cast<float>(1.0 - config_.beta1);
  const float one_minus_beta2 = static_cast<float>(1.0 - config_.beta2);
  const float epsilon = static_cast<float>(config_.epsilon);
  const Eigen::Index size = m_.size();
  threads = engine::UsableThreads(threads);
  constexpr Eigen::Index kAlign = 16;  // floats: 64 bytes, Eigen's largest packet here
  auto bound = [&](int part) {
    return part == threads ? size : (size * part / threads) / kAlign * kAlign;
  };
  engine::ParallelFor(threads, threads, engine::Spread::kStatic, [&](int part, int) {
    const Eigen::Index begin = bound(part), count = bound(part + 1) - begin;
    if (count <= 0) return;
    auto m = m_.segment(begin, count).array();
    auto v = v_.segment(begin, count).array();
    const auto g = grads.segment(begin, count).array();
    m = beta1 * m + one_minus_beta1 * g;
    v = beta2 * v + one_minus_beta2 * g.square();
    params.segment(begin, count).array() -= lr_t * m / (v.sqrt() + epsilon);
  });
}

void Adam::Save(hid_t group) const {
  namespace h5 = engine::h5;
  h5::WriteFloats(group, "m", m_.data(), static_cast<size_t>(m_.size()));
  h5::WriteFloats(group, "v", v_.data(), static_cast<size_t>(v_.size()));
  h5::WriteAttribute(group, "steps", steps_);
  h5::WriteAttribute(group, "learning_rate", config_.learning_rate);
  h5::WriteAttribute(group, "beta1", config_.beta1);
  h5::WriteAttribute(group, "beta2", config_.beta2);
  h5::WriteAttribute(group, "epsilon", config_.epsilon);
}

void Adam::Load(hid_t group) {
  namespace h5 = engine::h5;
  const std::vector<float> m = h5::ReadFloats(group, "m");
  const std::vector<float> v = h5::ReadFloats(group, "v");
  if (static_cast<Eigen::Index>(m.size()) != m_.size() ||
      static_cast<Eigen::Index>(v.size()) != v_.size()) {
    throw engine::InputError("saved Adam state has " + std::to_string(m.size()) +
                             " entries, expected " + std::to_string(m_.size()));
  }
  m_ = Eigen::Map<const Eigen::VectorXf>(m.data(), m_.size());
  v_ = Eigen::Map<const Eigen::VectorXf>(v.data(), v_.size());
  steps_ = h5::ReadInt64Attribute(group, "steps");
  config_.learning_rate = h5::ReadDoubleAttribute(group, "learning_rate");
  config_.beta1 = h5::ReadDoubleAttribute(group, "beta1");
  config_.beta2 = h5::ReadDoubleAttribute(group, "beta2");
  config_.epsilon = h5::ReadDoubleAttribute(group, "epsilon");
}

void PolyakUpdate(Eigen::Ref<Eigen::VectorXf> target,
                  const Eigen::Ref<const Eigen::VectorXf>& source, double polyak) {
  IM3HRL_DEMAND(target.size() == source.size(),
                "Polyak update of " << target.size() << " from " << source.size());
  const float keep = static_cast<float>(polyak);
  const float take = static_cast<float>(1.0 - polyak);
  target.array() = keep * target.array() + take * source.array();
}

void AddGradient(Eigen::Ref<Eigen::VectorXf> total,
                 const Eigen::Ref<const Eigen::VectorXf>& gradient) {
  IM3HRL_DEMAND(total.size() == gradient.size(),
                "gradient sum of " << total.size() << " and " << gradient.size());
  total += gradient;
}

}  // namespace im3hrl::algorithms::nn
