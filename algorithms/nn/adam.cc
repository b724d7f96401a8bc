#include "algorithms/nn/adam.h"

#include <cmath>
#include <string>
#include <vector>

#include "engine/core/check.h"
#include "engine/core/parallel_for.h"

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

void Adam::Archive(engine::StateArchive& a) {
  a.Array("m", m_);
  a.Array("v", v_);
  a.Value("steps", steps_);
  a.Value("learning_rate", config_.learning_rate);
  a.Value("beta1", config_.beta1);
  a.Value("beta2", config_.beta2);
  a.Value("epsilon", config_.epsilon);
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
