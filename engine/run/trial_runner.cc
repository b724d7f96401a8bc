#include "engine/run/trial_runner.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "engine/core/check.h"
#include "engine/core/parallel_for.h"
#include "engine/core/rng.h"

namespace im3hrl::engine {
namespace {

// The envs and episode buffers of the lanes a trial's episodes run on (one per thread), and
// the team the trial's processes form (TrialParallelism) with its message buffers.
struct Lanes {
  std::vector<ModularGoalEnv*> envs;
  std::vector<Episode> scratch;  // an evaluation episode per lane
  Team* team = nullptr;
  std::vector<char> send, received;
  std::vector<size_t> sizes;
  int count() const { return static_cast<int>(envs.size()); }
  bool shared() const { return team != nullptr && team->size() > 1; }
};

void PutEpisode(const Episode& e, ByteWriter& w) {
  w.Put(e.index);
  w.Put<int32_t>(e.module);
  w.Put<int32_t>(e.steps);
  w.Put<uint8_t>(e.self_evaluation);
  w.Put<uint8_t>(e.success);
  w.Put<uint8_t>(e.goal_chosen);
  for (const std::vector<float>* v :
       {&e.obs, &e.ag, &e.goal, &e.env_goal, &e.chosen_goal, &e.actions}) {
    w.PutFloats(*v);
  }
}

void GetEpisode(ByteReader& r, Episode& e) {
  e.index = r.Get<int64_t>();
  e.module = r.Get<int32_t>();
  e.steps = r.Get<int32_t>();
  e.self_evaluation = r.Get<uint8_t>() != 0;
  e.success = r.Get<uint8_t>() != 0;
  e.goal_chosen = r.Get<uint8_t>() != 0;
  for (std::vector<float>* v : {&e.obs, &e.ag, &e.goal, &e.env_goal, &e.chosen_goal, &e.actions}) {
    r.GetFloats(*v);
  }
}

// Items [0, count) of one step of the trial (episodes): without a team all of them on the
// lanes; with one, this rank's block (whole units of `unit` items: a worker's envs) on its
// lanes, then every rank's results to every rank — put(i, writer) packs item i's result,
// get(i, reader) unpacks one computed elsewhere. An error or `stop` on any rank is thrown on
// every rank after the exchange, so no rank is left waiting in the next one.
template <typename Run, typename Put, typename Get>
void RunShared(Lanes& lanes, int count, int unit, bool stop, Run run, Put put, Get get) {
  if (!lanes.shared()) {
    if (stop) throw std::runtime_error("interrupted");
    ParallelFor(lanes.count(), count, Spread::kDynamic, run);
    return;
  }
  Team& team = *lanes.team;
  auto block = [&](int rank) {
    const auto [a, b] = team.Block(count / unit, rank);
    return std::pair<int, int>{a * unit, b * unit};
  };
  const auto [first, last] = block(team.rank());
  std::string error;
  if (!stop) {
    try {
      ParallelFor(lanes.count(), last - first, Spread::kDynamic,
                  [&](int i, int lane) { run(first + i, lane); });
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  lanes.send.clear();
  ByteWriter writer(lanes.send);
  writer.Put<uint8_t>(stop);
  writer.PutString(error);
  if (!stop && error.empty()) {
    for (int i = first; i < last; ++i) put(i, writer);
  }
  team.AllGather(lanes.send.data(), lanes.send.size(), lanes.received, lanes.sizes);
  std::string first_error;
  bool any_stop = false;
  size_t offset = 0;
  for (int rank = 0; rank < team.size(); ++rank) {
    ByteReader reader(lanes.received.data() + offset, lanes.sizes[rank]);
    offset += lanes.sizes[rank];
    const bool rank_stop = reader.Get<uint8_t>() != 0;
    const std::string rank_error = reader.GetString();
    any_stop |= rank_stop;
    if (!rank_error.empty() && first_error.empty()) {
      first_error = rank_error + " (on rank " + std::to_string(rank) + ")";
    }
    if (rank == team.rank() || rank_stop || !rank_error.empty()) continue;
    const auto [a, b] = block(rank);
    for (int i = a; i < b; ++i) get(i, reader);
  }
  if (!first_error.empty()) throw std::runtime_error(first_error);
  if (any_stop) throw std::runtime_error("interrupted");
}

EvaluationRow Evaluate(Lanes& lanes, Agent& agent, const ScheduleConfig& schedule,
                       EvalModules eval_modules, uint64_t seed, int epoch, int64_t training_episode,
                       int64_t env_steps, int64_t& eval_counter) {
  const EnvLayout& layout = lanes.envs[0]->layout();
  const int n = layout.num_modules();
  const int count = schedule.eval_episodes;
  std::vector<int> module_of(count);
  std::vector<char> success_of(count);
  for (int i = 0; i < count; ++i) {
    if (eval_modules == EvalModules::kBalanced) {
      module_of[i] = i % n;
    } else {
      Rng rng(seed, "eval.module", static_cast<uint64_t>(eval_counter + i));
      module_of[i] = static_cast<int>(rng.UniformInt(n));
    }
  }
  RunShared(
      lanes, count, 1, false,
      [&](int i, int lane) {
        Episode& episode = lanes.scratch[lane];
        RunEpisode(*lanes.envs[lane], agent, module_of[i], ActMode::kExploit, seed, "eval",
                   eval_counter + i, training_episode, episode, EpisodeKind::kTestEvaluation, lane);
        success_of[i] = episode.success ? 1 : 0;
      },
      [&](int i, ByteWriter& w) { w.Put(success_of[i]); },
      [&](int i, ByteReader& r) { success_of[i] = r.Get<char>(); });
  eval_counter += count;
  std::vector<int32_t> attempts(n, 0), successes(n, 0);
  for (int i = 0; i < count; ++i) {
    ++attempts[module_of[i]];
    successes[module_of[i]] += success_of[i];
  }
  EvaluationRow row;
  row.epoch = epoch;
  row.episode = training_episode;
  row.env_steps = env_steps;
  row.success.resize(n);
  row.episodes = attempts;
  double achievable_sum = 0.0;
  int achievable_count = 0;
  for (int m = 0; m < n; ++m) {
    row.success[m] = attempts[m] > 0 ? static_cast<float>(successes[m]) / attempts[m]
                                     : std::numeric_limits<float>::quiet_NaN();
    if (layout.modules[m].achievable && attempts[m] > 0) {
      achievable_sum += row.success[m];
      ++achievable_count;
    }
  }
  row.success_achievable = achievable_count > 0
                               ? static_cast<float>(achievable_sum / achievable_count)
                               : std::numeric_limits<float>::quiet_NaN();
  return row;
}

}  // namespace

void RunEpisode(ModularGoalEnv& env, Agent& agent, int module, ActMode mode, uint64_t seed,
                const char* stream_prefix, int64_t stream_index, int64_t training_episode,
                Episode& episode, EpisodeKind kind, int lane) {
  const EnvLayout& layout = env.layout();
  const int T = layout.episode_steps;
  const int obs_dim = layout.obs_dim, ag_dim = layout.ag_dim, act_dim = layout.action_dim;
  const int goal_dim = layout.goal_dim();
  const int slot = layout.goal_offset(module);
  const std::string prefix(stream_prefix);
  const uint64_t index = static_cast<uint64_t>(stream_index);
  Rng reset_rng(seed, prefix + ".reset", index);
  Rng goal_rng(seed, prefix + ".goal", index);
  Rng act_rng(seed, prefix + ".act", index);
  Rng choose_rng(seed, prefix + ".choose_goal", index);  // a stream of its own: others unchanged

  episode.index = training_episode;
  episode.module = module;
  episode.steps = T;
  episode.obs.resize(static_cast<size_t>(T + 1) * obs_dim);
  episode.ag.resize(static_cast<size_t>(T + 1) * ag_dim);
  episode.goal.assign(static_cast<size_t>(T) * goal_dim, 0.0f);
  episode.actions.resize(static_cast<size_t>(T) * act_dim);

  std::vector<float> goal(goal_dim, 0.0f);
  const bool union_goals = agent.UsesUnionGoals();
  env.Reset(reset_rng, training_episode, episode.obs.data());
  for (int m = 0; m < layout.num_modules(); ++m) {
    if (union_goals || m == module)
      env.SampleGoal(m, goal_rng, goal.data() + layout.goal_offset(m));
  }
  const int module_goal_dim = layout.modules[module].goal_dim;
  episode.env_goal.assign(goal.begin() + slot, goal.begin() + slot + module_goal_dim);
  episode.goal_chosen = !union_goals && agent.ChooseGoal(lane, module, episode.obs.data(), kind,
                                                         choose_rng, &goal[slot]);
  if (episode.goal_chosen) {
    episode.chosen_goal.assign(goal.begin() + slot, goal.begin() + slot + module_goal_dim);
  } else {
    episode.chosen_goal.clear();
  }
  env.AchievedGoal(episode.obs.data(), episode.ag.data());
  agent.BeginEpisode(lane, module, mode);
  float reward = -1.0f;
  for (int t = 0; t < T; ++t) {
    const float* obs = episode.obs.data() + static_cast<size_t>(t) * obs_dim;
    float* action = episode.actions.data() + static_cast<size_t>(t) * act_dim;
    agent.Act(lane, obs, module, goal.data(), mode, act_rng, action);
    for (int i = 0; i < act_dim; ++i) {
      // A diverged policy: the trial fails with where, rather than stepping the env with NaNs.
      if (!std::isfinite(action[i])) {
        throw std::runtime_error("non-finite action from the agent: action[" + std::to_string(i) +
                                 "] = " + std::to_string(action[i]) + " at step " +
                                 std::to_string(t) + " of " + prefix + " episode " +
                                 std::to_string(stream_index) + " (module " +
                                 layout.modules[module].name + ")");
      }
    }
    float* next_obs = episode.obs.data() + static_cast<size_t>(t + 1) * obs_dim;
    env.Step(action, next_obs);
    float* next_ag = episode.ag.data() + static_cast<size_t>(t + 1) * ag_dim;
    env.AchievedGoal(next_obs, next_ag);
    // The stored goal is the post-step goal (the Stack goal follows cube 2; reference Q2).
    for (int m = 0; m < layout.num_modules(); ++m) {
      if (union_goals || m == module)
        env.TrackGoal(m, next_obs, goal.data() + layout.goal_offset(m));
    }
    std::copy(goal.begin(), goal.end(), episode.goal.begin() + static_cast<size_t>(t) * goal_dim);
    reward = env.Reward(module, next_ag, goal.data() + slot);
  }
  episode.success = T > 0 && reward == 0.0f;
}

int64_t TotalTrainingEpisodes(const ScheduleConfig& schedule) {
  return int64_t{schedule.epochs} * schedule.cycles * schedule.episodes_per_cycle();
}

void RunTrial(ModularGoalEnv& env, Agent& agent, const ScheduleConfig& schedule, uint64_t seed,
              TrialObserver& observer, TrialCheckpointer* checkpointer, const TrialProgress* resume,
              const TrialParallelism& parallel) {
  const EnvLayout& layout = env.layout();
  const int n_modules = layout.num_modules();
  const int T = layout.episode_steps;
  Lanes lanes;
  lanes.envs.push_back(&env);
  lanes.team = parallel.team;
  for (ModularGoalEnv* e : parallel.more_envs) {
    IM3HRL_DEMAND(e != nullptr && e != &env, "each lane needs an env of its own");
    lanes.envs.push_back(e);
  }
  const int wanted = UsableThreads(lanes.count());
  const int supported = agent.PrepareLanes(wanted);
  IM3HRL_DEMAND(supported >= 1 && supported <= wanted,
                "the agent prepared " << supported << " acting lanes of " << wanted);
  lanes.envs.resize(supported);
  lanes.scratch.resize(lanes.count());
  std::vector<Episode> episodes(schedule.episodes_per_cycle());  // a rollout call's, by slot
  std::vector<int> modules(schedule.episodes_per_cycle());
  std::vector<char> self_eval(schedule.workers);
  std::vector<float> metrics(agent.TrainMetricNames().size());
  TrialProgress start;
  if (resume != nullptr) start = *resume;
  int64_t training_episode = start.training_episode, env_steps = start.env_steps,
          eval_counter = start.eval_counter, rollout_call = start.rollout_call;
  const EvalModules eval_modules = schedule.eval_modules;
  const SelfEvaluationModules self_evaluation_modules = schedule.self_evaluation_modules;

  if (schedule.evaluate_before_training && resume == nullptr) {
    observer.OnEvaluation(
        Evaluate(lanes, agent, schedule, eval_modules, seed, -1, 0, 0, eval_counter));
  }
  for (int epoch = start.next_epoch; epoch < schedule.epochs; ++epoch) {
    for (int cycle = 0; cycle < schedule.cycles; ++cycle, ++rollout_call) {
      const bool stop = observer.StopRequested();  // thrown after the rollouts' exchange
      // Modules and self-evaluation flags are fixed at the start of the call, from the
      // probabilities of the previous call, as rank 0 does in the reference.
      for (int w = 0; w < schedule.workers; ++w) {
        Rng flag_rng(seed, "trial.self_evaluation",
                     static_cast<uint64_t>(rollout_call * schedule.workers + w));
        self_eval[w] = flag_rng.Bernoulli(schedule.p_eval) ? 1 : 0;
        for (int e = 0; e < schedule.envs_per_worker; ++e) {
          const int slot = w * schedule.envs_per_worker + e;
          Rng module_rng(seed, "trial.module", static_cast<uint64_t>(training_episode + slot));
          const bool uniform =
              self_eval[w] && self_evaluation_modules == SelfEvaluationModules::kUniform;
          modules[slot] = uniform ? static_cast<int>(module_rng.UniformInt(n_modules))
                                  : agent.SelectModule(module_rng);
          if (modules[slot] < 0 || modules[slot] >= n_modules) {
            throw std::runtime_error("the agent selected module " + std::to_string(modules[slot]) +
                                     " of " + std::to_string(n_modules));
          }
        }
      }
      // The call's episodes on the lanes (each a pure function of the agent's state and its
      // slot's streams), then handed to the agent in slot order, as one thread would.
      RunShared(
          lanes, schedule.episodes_per_cycle(), schedule.envs_per_worker, stop,
          [&](int slot, int lane) {
            const int w = slot / schedule.envs_per_worker;
            const int64_t index = training_episode + slot;
            const ActMode mode = self_eval[w] ? ActMode::kExploit : ActMode::kExplore;
            const EpisodeKind kind =
                self_eval[w] ? EpisodeKind::kSelfEvaluation : EpisodeKind::kTraining;
            Episode& episode = episodes[slot];
            RunEpisode(*lanes.envs[lane], agent, modules[slot], mode, seed, "train", index, index,
                       episode, kind, lane);
            episode.self_evaluation = self_eval[w] != 0;
          },
          [&](int slot, ByteWriter& w) { PutEpisode(episodes[slot], w); },
          [&](int slot, ByteReader& r) { GetEpisode(r, episodes[slot]); });
      for (const Episode& episode : episodes) {
        if (episode.self_evaluation) agent.RecordSelfEvaluation(episode.module, episode.success);
        if (!episode.self_evaluation || schedule.store_self_evaluation) agent.Store(episode);
      }
      training_episode += schedule.episodes_per_cycle();
      env_steps += int64_t{schedule.episodes_per_cycle()} * T;
      agent.EndRolloutCall();
      observer.OnCurriculum(training_episode, agent.Curriculum());
      agent.TrainCycle(metrics);
      observer.OnTrain(training_episode, metrics);
      observer.OnCycle(training_episode);
    }
    observer.OnEvaluation(Evaluate(lanes, agent, schedule, eval_modules, seed, epoch,
                                   training_episode, env_steps, eval_counter));
    if (checkpointer != nullptr && epoch + 1 < schedule.epochs &&
        (epoch + 1) % checkpointer->every_epochs() == 0) {
      checkpointer->Save({epoch + 1, training_episode, env_steps, eval_counter, rollout_call},
                         agent);
    }
  }
}

}  // namespace im3hrl::engine
