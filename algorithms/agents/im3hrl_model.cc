// Im3hrlAgent's dynamics model: its training schedule and its held-out diagnostics.
#include <algorithm>
#include <cmath>
#include <iterator>
#include <stdexcept>
#include <string>

#include "algorithms/agents/im3hrl_agent.h"

namespace im3hrl::algorithms::agents {
namespace {

void ResizeSet(models::TransitionSet& set, int obs_dim, int action_dim, int n) {
  set.state.resize(obs_dim, n);
  set.action.resize(action_dim, n);
  set.next_state.resize(obs_dim, n);
}

}  // namespace

void Im3hrlAgent::TrainModel(std::vector<float>& metrics) {
  const DynamicsConfig& mc = config_.model;
  // Without training steps there is no model to relabel with; the untrained control needs none.
  if (replay_.store().live_episodes() == 0 || (mc.learn && mc.train_steps == 0)) return;
  engine::Rng rng(seed_, "agent.model", static_cast<uint64_t>(cycles_));
  const int obs_dim = layout_.obs_dim, action_dim = layout_.action_dim;
  // The input scaler is refit on a fresh sample of real data every few cycles (PETS refits it
  // at every training call; its weights then see a slightly moved input scale).
  if (!model_trained_ || cycles_ % mc.scaler_refit_cycles == 0) {
    ResizeSet(scaler_set_, obs_dim, action_dim, mc.scaler_samples);
    replay_.SampleRealTransitions(mc.scaler_samples, rng, scaler_set_.state, scaler_set_.action,
                                  scaler_set_.next_state);
    model_.FitInputScaler(scaler_set_.state, scaler_set_.action);
  }
  if (!mc.learn) {  // the untrained-model control: the initial weights, no training steps
    model_trained_ = true;
    return;
  }
  if (model_batch_.size() != mc.batch_size) {
    ResizeSet(model_batch_, obs_dim, action_dim, mc.batch_size);
  }
  double nll = 0;
  for (int s = 0; s < mc.train_steps; ++s) {  // members in turn, each on its own minibatches
    replay_.SampleRealTransitions(mc.batch_size, rng, model_batch_.state, model_batch_.action,
                                  model_batch_.next_state);
    const double loss = model_.TrainStep(s % model_.members(), model_batch_.state,
                                         model_batch_.action, model_batch_.next_state);
    // A diverged model would turn every FGRS goal into NaN and the failure would surface later,
    // blamed on DDPG: stop here with the model's own numbers.
    if (!std::isfinite(loss)) {
      throw std::runtime_error("dynamics model diverged: NLL " + std::to_string(loss) +
                               " at training step " + std::to_string(s) + " of cycle " +
                               std::to_string(cycles_) + " (member " +
                               std::to_string(s % model_.members()) + ")");
    }
    nll += loss;
  }
  model_trained_ = true;
  metrics[Slot(kModelNll)] = static_cast<float>(nll / mc.train_steps);
}

void Im3hrlAgent::MeasureModelHorizons(std::vector<float>& metrics) {
  const std::vector<int>& slots = replay_.new_slots();
  if (!model_trained_ || slots.empty()) return;
  const replay::EpisodeStore& store = replay_.store();
  const int episodes = static_cast<int>(slots.size());
  const int T = layout_.episode_steps, obs_dim = layout_.obs_dim, act = layout_.action_dim;
  const int n_modules = layout_.num_modules();

  // One-step holdout MSE (MBPO's metric) over every transition of the new episodes, which no
  // model update has seen yet.
  ResizeSet(holdout_set_, obs_dim, act, episodes * T);
  for (int e = 0; e < episodes; ++e) {
    for (int t = 0; t < T; ++t) {
      const int c = e * T + t;
      holdout_set_.state.col(c) =
          Eigen::Map<const Eigen::VectorXf>(store.obs(slots[e], t), obs_dim);
      holdout_set_.next_state.col(c) =
          Eigen::Map<const Eigen::VectorXf>(store.obs(slots[e], t + 1), obs_dim);
      holdout_set_.action.col(c) =
          Eigen::Map<const Eigen::VectorXf>(store.action(slots[e], t), act);
    }
  }
  double mse = 0;
  for (int m = 0; m < model_.members(); ++m) mse += model_.HoldoutMse(m, holdout_set_);
  metrics[Slot(kModelHoldoutMse)] = static_cast<float>(mse / model_.members());

  // Open-loop rollouts of the real actions from s_0 (mean predictions, member = episode mod B):
  // the achieved-goal error per module at the recorded horizons.
  horizon_state_.resize(obs_dim, episodes);
  horizon_next_.resize(obs_dim, episodes);
  horizon_action_.resize(act, episodes);
  horizon_member_.resize(episodes);
  ag_pred_.resize(layout_.ag_dim);
  ag_real_.resize(layout_.ag_dim);
  for (int e = 0; e < episodes; ++e) {
    horizon_state_.col(e) = Eigen::Map<const Eigen::VectorXf>(store.obs(slots[e], 0), obs_dim);
    horizon_member_[e] = e % model_.members();
  }
  const int last = std::min(T, kModelHorizons[4]);
  for (int t = 0; t < last; ++t) {
    for (int e = 0; e < episodes; ++e) {
      horizon_action_.col(e) = Eigen::Map<const Eigen::VectorXf>(store.action(slots[e], t), act);
    }
    model_.PredictNextState(horizon_member_, horizon_state_, horizon_action_,
                            models::PredictMode::kMean, nullptr, horizon_next_);
    horizon_state_.swap(horizon_next_);
    const int h = t + 1;
    const int hi =
        static_cast<int>(std::find(std::begin(kModelHorizons), std::end(kModelHorizons), h) -
                         std::begin(kModelHorizons));
    if (hi == static_cast<int>(std::size(kModelHorizons))) continue;
    std::vector<double> error(n_modules, 0.0);
    for (int e = 0; e < episodes; ++e) {
      env_.AchievedGoal(horizon_state_.col(e).data(), ag_pred_.data());
      env_.AchievedGoal(store.obs(slots[e], h), ag_real_.data());
      for (int m = 0; m < n_modules; ++m) {
        const engine::ModuleInfo& info = layout_.modules[m];
        double sq = 0;
        for (int d = 0; d < info.goal_dim; ++d) {
          const double diff = double(ag_pred_[info.ag_offset + d]) - ag_real_[info.ag_offset + d];
          sq += diff * diff;
        }
        error[m] += std::sqrt(sq);
      }
    }
    for (int m = 0; m < n_modules; ++m) {
      metrics[HorizonSlot(hi, m)] = static_cast<float>(error[m] / episodes);
    }
  }
}

}  // namespace im3hrl::algorithms::agents
