#include "experiments/bench/bench_scale.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "algorithms/agents/curious_agent.h"
#include "algorithms/agents/im3hrl_agent.h"
#include "algorithms/agents/random_agent.h"
#include "algorithms/learners/ddpg.h"
#include "algorithms/replay/module_replay.h"
#include "engine/core/build_info.h"
#include "engine/core/parallel_for.h"
#include "engine/core/team.h"
#include "engine/run/trial_runner.h"
#include "experiments/bench/im3hrl_breakdown.h"
#include "experiments/bench/im3hrl_update.h"
#include "experiments/bench/median.h"
#include "sim/task/modular_fetch_env.h"

namespace im3hrl::experiments {
namespace {

namespace alg = algorithms;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

bool SameBits(const Eigen::VectorXf& a, const Eigen::VectorXf& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(float) * a.size()) == 0;
}

void SpeedupLine(const char* metric, double one, double two) {
  std::printf("BENCH %s ours=%.4g reference=%.4g ratio=%.3f unit=ratio\n", metric, two, one,
              two / one);
}

// Median seconds of `repetitions` paper-size updates on `threads` threads (and the ranks of
// `team`, if any), after one warm-up.
double UpdateSeconds(const alg::learners::Ddpg& initial, const alg::replay::TransitionBatch& batch,
                     int workers, int threads, engine::Team* team, int repetitions,
                     Eigen::VectorXf* first_params) {
  alg::learners::Ddpg ddpg = initial;
  ddpg.set_threads(threads);
  ddpg.set_team(team);
  ddpg.Update(batch.data, workers);
  *first_params = ddpg.actor().params();
  std::vector<double> times;
  for (int r = 0; r < repetitions; ++r) {
    const auto start = Clock::now();
    ddpg.Update(batch.data, workers);
    times.push_back(Seconds(start));
  }
  return Median(times);
}

class NullObserver final : public engine::TrialObserver {
 public:
  void OnEvaluation(const engine::EvaluationRow&) override {}
  void OnCurriculum(int64_t, const engine::CurriculumState&) override {}
  void OnTrain(int64_t, const std::vector<float>&) override {}
};

// The 4-module Fetch env of the small-scale trials, and one more per further thread (the
// episodes of a rollout call run on all of them at once).
struct TrialEnvs {
  explicit TrialEnvs(int threads) : env(Config()) {
    for (int t = 1; t < threads; ++t) {
      lanes.push_back(std::make_unique<sim::task::ModularFetchEnv>(Config()));
      more.push_back(lanes.back().get());
    }
  }
  static sim::task::ModularFetchEnvConfig Config() {
    sim::task::ModularFetchEnvConfig config;
    config.task.modules = {"reach", "push", "pick_place", "stack"};
    return config;
  }
  sim::task::ModularFetchEnv env;
  std::vector<std::unique_ptr<sim::task::ModularFetchEnv>> lanes;
  std::vector<engine::ModularGoalEnv*> more;
};

engine::ScheduleConfig SmallSchedule(int epochs, int cycles) {
  engine::ScheduleConfig schedule;
  schedule.epochs = epochs;
  schedule.cycles = cycles;
  schedule.workers = 2;
  schedule.envs_per_worker = 2;
  schedule.updates = 40;
  schedule.eval_episodes = 4;
  schedule.evaluate_before_training = false;
  return schedule;
}

// Seconds of one short CURIOUS trial on `threads` cores per trial (and the ranks of `team`, if
// any), and its final actor.
double TrialSeconds(int cycles, int threads, engine::Team* team, Eigen::VectorXf* params) {
  TrialEnvs envs(threads);
  const engine::ScheduleConfig schedule = SmallSchedule(1, cycles);
  const engine::AgentContext context{envs.env, schedule, 3, threads, team};
  alg::agents::CuriousAgent agent(alg::agents::CuriousConfig{}, context);
  NullObserver observer;
  const auto start = Clock::now();
  engine::RunTrial(envs.env, agent, schedule, 3, observer, nullptr, nullptr, {envs.more, team});
  const double seconds = Seconds(start);
  *params = agent.ddpg().actor().params();
  return seconds;
}

// The time of each evaluation (one per epoch's end).
class EpochClock final : public engine::TrialObserver {
 public:
  void OnEvaluation(const engine::EvaluationRow&) override { ends.push_back(Clock::now()); }
  void OnCurriculum(int64_t, const engine::CurriculumState&) override {}
  void OnTrain(int64_t, const std::vector<float>&) override {}
  std::vector<Clock::time_point> ends;
};

// Seconds of the timed half of a short IM3HRL trial: a first epoch of `cycles` fills the replay
// (FGRS waits for model.warmup_episodes, set to that epoch's episodes), the second — timed —
// relabels with FGRS, trains the ensemble and the proposer every cycle; `worker_chunks` as the
// spec key (FGRS and the proposer chunk by chunk). Its final low-level actor in `params`; false
// if FGRS was not active.
bool Im3hrlTrialSeconds(int cycles, int threads, engine::Team* team, bool worker_chunks,
                        double* seconds, Eigen::VectorXf* params) {
  TrialEnvs envs(threads);
  const engine::ScheduleConfig schedule = SmallSchedule(2, cycles);
  const engine::AgentContext context{envs.env, schedule, 3, threads, team};
  alg::agents::Im3hrlConfig config;
  config.model.warmup_episodes = cycles * schedule.workers * schedule.envs_per_worker;
  config.worker_chunks = worker_chunks;
  alg::agents::Im3hrlAgent agent(config, context);
  EpochClock clock;
  engine::RunTrial(envs.env, agent, schedule, 3, clock, nullptr, nullptr, {envs.more, team});
  *seconds = std::chrono::duration<double>(Clock::now() - clock.ends.front()).count();
  *params = agent.ddpg().actor().params();
  return agent.fgrs_active();
}

// A replay of random-policy episodes on the 8-module Fetch env, a paper-size minibatch
// (19 workers × 256) from it, and a DDPG learner whose normalisers have seen it.
struct UpdateSetup {
  int workers = 19;
  alg::replay::TransitionBatch batch;
  std::unique_ptr<alg::learners::Ddpg> ddpg;
};

UpdateSetup PaperSizeUpdate() {
  sim::task::ModularFetchEnvConfig env_config;
  env_config.task.modules = {"reach",      "push",       "pick_place", "stack",
                             "distractor", "distractor", "distractor", "distractor"};
  sim::task::ModularFetchEnv env(env_config);
  const engine::EnvLayout& layout = env.layout();
  UpdateSetup setup;
  const int episodes = 64;
  alg::agents::RandomAgent random(alg::agents::RandomAgentConfig{}, layout);
  alg::replay::ModuleReplay replay(env, alg::replay::ReplayConfig{}, setup.workers, episodes);
  engine::Rng store_rng(1, "bench_scale.store");
  for (int i = 0; i < episodes; ++i) {
    engine::Episode episode;
    engine::RunEpisode(env, random, i % 4, engine::ActMode::kExplore, 1, "bench", i, i, episode);
    replay.Store(episode, store_rng);
  }
  engine::Rng sample_rng(1, "bench_scale.sample");
  replay.Sample(std::vector<double>(layout.num_modules(), 1.0 / layout.num_modules()),
                setup.workers * 256, sample_rng, setup.batch);
  engine::Rng init(1, "bench_scale.init");
  setup.ddpg = std::make_unique<alg::learners::Ddpg>(
      alg::learners::DdpgConfig{},
      alg::learners::DdpgDims{layout.obs_dim, layout.num_modules(), layout.goal_dim(),
                              layout.action_dim},
      init);
  setup.ddpg->UpdateNormalizers(setup.batch.data.o, setup.batch.data.g);
  return setup;
}

void PrintBuild(const char* title) {
  std::printf("%s (OpenMP: %s, MPI: %s)\n", title,
              engine::HaveParallelThreads() ? "yes" : "no: everything runs on one thread",
              engine::HaveMpi() ? "yes" : "no");
  std::printf("build: isa=%s, %s; %s\n", engine::GetBuildInfo().isa, engine::GetBuildInfo().flags,
              engine::CpuModel().c_str());
}

// One rank's, or all ranks', timings of the update, the CURIOUS trial and the IM3HRL trial.
// One IM3HRL variant's times and final actor (index: worker_chunks false, true).
struct Im3hrlTiming {
  std::vector<double> seconds;
  Eigen::VectorXf params;
  bool fgrs_active = true;
  void Add(int cycles, int threads, engine::Team* team, bool worker_chunks) {
    double t = 0;
    fgrs_active &= Im3hrlTrialSeconds(cycles, threads, team, worker_chunks, &t, &params);
    seconds.push_back(t);
  }
};

struct Timing {
  std::vector<double> update, trial;
  Im3hrlTiming im3hrl[2];
  double received = 0, shared_read = 0;  // bytes per update
  Eigen::VectorXf update_params, trial_params;
};

// bench mpi's lines for the update and the CURIOUS trial (rank 0 alone, data mode through shared
// memory and as messages, the trial-parallel share-out); true if every pair has the same bits.
bool ReportMpi(const BenchScaleArgs& args, int ranks, int machines, int reps, double param_bytes,
               const Timing& alone, const Timing& shared, const Timing& messages, double slowest) {
  const int trial_episodes = args.cycles * 4;
  const double u1 = Median(alone.update), t1 = Median(alone.trial);
  bool same = true;
  for (const Timing* m : {&shared, &messages}) {
    same = same && SameBits(alone.update_params, m->update_params) &&
           SameBits(alone.trial_params, m->trial_params);
  }
  const double shared_update = Median(shared.update), shared_trial = Median(shared.trial);
  const double messages_update = Median(messages.update), messages_trial = Median(messages.trial);
  std::printf(
      "DDPG update, 19 x 256 (median of %d rounds of %d): 1 rank %.1f ms; %d ranks %.1f ms "
      "through shared memory on %d machine(s) (rank 0 read %.2f MB of the others' writes and "
      "received %.2f MB per update), %.1f ms as messages (received %.2f MB); same bits: %s\n",
      static_cast<int>(alone.update.size()), reps, 1e3 * u1, ranks, 1e3 * shared_update, machines,
      shared.shared_read / 1e6, shared.received / 1e6, 1e3 * messages_update,
      messages.received / 1e6, same ? "yes" : "NO");
  std::printf(
      "CURIOUS trial, %d cycles x 4 episodes + 40 updates of 2 x 256 (median of %d rounds): 1 "
      "rank %.1f s (%.2f episodes/s); %d ranks %.1f s (%.2f episodes/s) through shared memory, "
      "%.1f s as messages\n",
      args.cycles, static_cast<int>(alone.trial.size()), t1, trial_episodes / t1, ranks,
      shared_trial, trial_episodes / shared_trial, messages_trial);
  // Per update and rank, for W = 19 chunks on K = 19 ranks: as messages every other rank's
  // chunk, (W − W/K) of them; through shared memory the others' chunks' part of this rank's
  // slice, (W − W/K)·P/K, and the others' slices of the sum, P·(K − 1)/K. On several machines a
  // machine's first rank receives the sum so far and the whole sum, 2·P at most.
  const double p = param_bytes;  // the actor's and the critic's, fp32
  const int w = 19, k = 19;
  std::printf(
      "projection (not measured): 19 ranks on one machine read %.2f MB each per update of "
      "shared memory; on 4 machines each machine's first rank receives %.2f MB (the sum so far "
      "and the whole sum), against %.1f MB for each rank as messages (%d of 19 chunks of "
      "%.2f MB)\n",
      ((w - w / k) * p / k + p * (k - 1) / k) / 1e6, 2 * p / 1e6, p * (w - w / k) / 1e6, w - w / k,
      p / 1e6);
  std::printf(
      "trials mode: %d trials at once, one per rank, in %.1f s (the slowest) against one alone "
      "in %.1f s\n",
      ranks, slowest, t1);
  const std::string prefix = "mpi_" + std::to_string(ranks) + "rank_";
  SpeedupLine((prefix + "trials_speedup").c_str(), 1 / t1, ranks / slowest);
  SpeedupLine((prefix + "speedup").c_str(), trial_episodes / t1, trial_episodes / shared_trial);
  SpeedupLine((prefix + "speedup_messages").c_str(), trial_episodes / t1,
              trial_episodes / messages_trial);
  SpeedupLine((prefix + "update_speedup").c_str(), 1 / u1, 1 / shared_update);
  SpeedupLine((prefix + "update_speedup_messages").c_str(), 1 / u1, 1 / messages_update);
  std::printf("BENCH mpi_update_bytes ours=%.0f unit=bytes\n", messages.received);
  std::printf("BENCH mpi_update_shared_bytes ours=%.0f unit=bytes\n", shared.shared_read);
  return same;
}

// The IM3HRL trial (FGRS active) on one core or rank (`alone`) and on all (`all`): its line and
// BENCH `metric`; true if FGRS was active and the bits agree.
// Both variants: worker_chunks false (`metric`) and true (`metric` with "_worker_chunks"
// before "_speedup").
bool ReportIm3hrl(const BenchScaleArgs& args, const std::string& one_label,
                  const std::string& all_label, const std::string& metric,
                  const Im3hrlTiming* alone, const Im3hrlTiming* all) {
  bool ok = true;
  for (int chunks = 0; chunks < 2; ++chunks) {
    const double one = Median(alone[chunks].seconds), many = Median(all[chunks].seconds);
    const bool active = alone[chunks].fgrs_active && all[chunks].fgrs_active;
    const bool same = SameBits(alone[chunks].params, all[chunks].params);
    const int episodes = args.im3hrl_cycles * 4;
    std::printf(
        "IM3HRL trial, FGRS active, worker_chunks = %s (timed: %d cycles x 4 episodes + 40 "
        "updates of 2 x 256, after a warm-up epoch as long; median of %d rounds): %s %.1f s "
        "(%.2f episodes/s), %s %.1f s (%.2f episodes/s); FGRS active: %s; same bits: %s\n",
        chunks ? "true" : "false", args.im3hrl_cycles,
        static_cast<int>(alone[chunks].seconds.size()), one_label.c_str(), one, episodes / one,
        all_label.c_str(), many, episodes / many, active ? "yes" : "NO", same ? "yes" : "NO");
    std::string name = metric;
    if (chunks) name.insert(name.rfind("_speedup"), "_worker_chunks");
    SpeedupLine(name.c_str(), episodes / one, episodes / many);
    ok = ok && active && same;
  }
  return ok;
}

// The paper-size IM3HRL update (im3hrl_update.h) on one core or rank and on all: its line and
// BENCH `metric`; true if FGRS was active and the bits agree.
bool ReportIm3hrlUpdate(const std::string& one_label, const std::string& all_label,
                        const std::string& metric, double one, double all, bool active, bool same) {
  std::printf(
      "IM3HRL update, 19 x 256, worker_chunks = true (FGRS, 1/4 ensemble step, proposer, DDPG; "
      "median of cycles of 4): %s %.1f ms, %s %.1f ms; FGRS active: %s; same bits: %s\n",
      one_label.c_str(), 1e3 * one, all_label.c_str(), 1e3 * all, active ? "yes" : "NO",
      same ? "yes" : "NO");
  SpeedupLine(metric.c_str(), 1 / one, 1 / all);
  return active && same;
}

// The paper-size IM3HRL update part by part: its serial fraction and the projection from it.
void PrintIm3hrlBreakdown(int reps) {
  FgrsSetup setup(19, alg::nn::NnSpec{}, 1);
  alg::agents::FgrsStats stats;
  ReportIm3hrlBreakdown(setup, RelabelMillis(setup, reps, &stats), reps);
}

// The paper-size IM3HRL update on rank 0 alone, then on all ranks through shared memory.
struct UpdatePair {
  double alone = 0, all = 0;
  Eigen::VectorXf alone_params, all_params;
  bool active = true;
};
UpdatePair Im3hrlUpdateAloneAndShared(const BenchScaleArgs& args, engine::Team& team, int reps) {
  UpdatePair u;
  if (args.im3hrl_cycles <= 0) return u;
  if (team.rank() == 0) {
    u.active &= Im3hrlPaperUpdateSeconds(1, nullptr, reps, &u.alone, &u.alone_params);
  }
  team.Barrier();
  team.set_memory_sharing(true);
  u.active &= Im3hrlPaperUpdateSeconds(1, &team, reps, &u.all, &u.all_params);
  return u;
}

}  // namespace

int BenchScaleCommand(const BenchScaleArgs& args) {
  const int reps = std::max(1, args.repetitions);
  PrintBuild("im3hrl bench scale — one trial on 1 and 2 cores");

  // A paper-size update and a short small-scale trial at 1 and 2 threads, in alternating rounds
  // whose medians are reported (a slow spell of the machine then touches both sides alike).
  const UpdateSetup setup = PaperSizeUpdate();
  std::vector<double> update_1s, update_2s, trial_1s, trial_2s;
  Eigen::VectorXf update_1, update_2, trial_1, trial_2;
  Im3hrlTiming im3hrl_1[2], im3hrl_2[2];
  const int trial_episodes = args.cycles * 4;
  for (int round = 0; round < std::max(1, args.rounds); ++round) {
    update_1s.push_back(
        UpdateSeconds(*setup.ddpg, setup.batch, setup.workers, 1, nullptr, reps, &update_1));
    update_2s.push_back(
        UpdateSeconds(*setup.ddpg, setup.batch, setup.workers, 2, nullptr, reps, &update_2));
    trial_1s.push_back(TrialSeconds(args.cycles, 1, nullptr, &trial_1));
    trial_2s.push_back(TrialSeconds(args.cycles, 2, nullptr, &trial_2));
    for (int chunks = 0; chunks < 2 && args.im3hrl_cycles > 0; ++chunks) {
      im3hrl_1[chunks].Add(args.im3hrl_cycles, 1, nullptr, chunks == 1);
      im3hrl_2[chunks].Add(args.im3hrl_cycles, 2, nullptr, chunks == 1);
    }
  }
  const double u1 = Median(update_1s), u2 = Median(update_2s);
  const double t1 = Median(trial_1s), t2 = Median(trial_2s);
  const int rounds = static_cast<int>(update_1s.size());
  std::printf(
      "DDPG update, 19 x 256 (median of %d rounds of %d): 1 thread %.1f ms (%.2f updates/s), "
      "2 threads %.1f ms (%.2f updates/s); same bits: %s\n",
      rounds, reps, 1e3 * u1, 1 / u1, 1e3 * u2, 1 / u2,
      SameBits(update_1, update_2) ? "yes" : "NO");
  std::printf(
      "CURIOUS trial, %d cycles x 4 episodes + 40 updates of 2 x 256 (median of %d rounds): 1 "
      "thread %.1f s (%.2f episodes/s), 2 threads %.1f s (%.2f episodes/s); same bits: %s\n",
      args.cycles, rounds, t1, trial_episodes / t1, t2, trial_episodes / t2,
      SameBits(trial_1, trial_2) ? "yes" : "NO");
  SpeedupLine("update_threads2_speedup", 1 / u1, 1 / u2);
  SpeedupLine("trial_threads2_speedup", trial_episodes / t1, trial_episodes / t2);
  bool same = SameBits(update_1, update_2) && SameBits(trial_1, trial_2);
  if (args.im3hrl_cycles > 0) {
    const bool im3hrl_same = ReportIm3hrl(args, "1 thread", "2 threads",
                                          "im3hrl_trial_threads2_speedup", im3hrl_1, im3hrl_2);
    double one = 0, two = 0;
    Eigen::VectorXf p1, p2;
    bool active = Im3hrlPaperUpdateSeconds(1, nullptr, reps, &one, &p1);
    active &= Im3hrlPaperUpdateSeconds(2, nullptr, reps, &two, &p2);
    const bool update_same =
        ReportIm3hrlUpdate("1 thread", "2 threads", "im3hrl_update_threads2_speedup", one, two,
                           active, SameBits(p1, p2));
    same = same && im3hrl_same && update_same;
    PrintIm3hrlBreakdown(reps);
  }
  return same ? 0 : 1;
}

int BenchMpiCommand(const BenchScaleArgs& args) {
  std::unique_ptr<engine::Team> team;
  try {
    team = engine::StartMpiTeam(nullptr, nullptr, args.ranks_per_machine);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  const bool root = team->rank() == 0;
  const int ranks = team->size();
  const int reps = std::max(1, args.repetitions);
  if (root) PrintBuild("im3hrl bench mpi — one trial on 1 rank and on all ranks (data mode)");
  const UpdateSetup setup = PaperSizeUpdate();
  // Rounds of: rank 0 alone (the others wait), then all ranks in data mode with the chunk
  // gradients in memory they share (the default on one machine), then as messages
  // (--no-shared-memory; what ranks on several machines exchange). Alternating rounds and their
  // medians keep a slow spell of a shared machine out of one side of a ratio (one core of the
  // 2-vCPU VM ran the same update in 90 to 117 ms within minutes).
  Timing alone, shared, messages;
  auto data_mode = [&](bool share, Timing& m) {
    team->set_memory_sharing(share);
    team->Barrier();
    const int64_t received = team->bytes_received(), read = team->shared_bytes_read();
    m.update.push_back(UpdateSeconds(*setup.ddpg, setup.batch, setup.workers, 1, team.get(), reps,
                                     &m.update_params));
    m.received = static_cast<double>(team->bytes_received() - received) / (reps + 1);  // warm-up
    m.shared_read = static_cast<double>(team->shared_bytes_read() - read) / (reps + 1);
    m.trial.push_back(TrialSeconds(args.cycles, 1, team.get(), &m.trial_params));
    for (int chunks = 0; chunks < 2 && args.im3hrl_cycles > 0 && share; ++chunks) {
      m.im3hrl[chunks].Add(args.im3hrl_cycles, 1, team.get(), chunks == 1);
    }
  };
  for (int round = 0; round < std::max(1, args.rounds); ++round) {
    if (root) {
      alone.update.push_back(UpdateSeconds(*setup.ddpg, setup.batch, setup.workers, 1, nullptr,
                                           reps, &alone.update_params));
      alone.trial.push_back(TrialSeconds(args.cycles, 1, nullptr, &alone.trial_params));
      for (int chunks = 0; chunks < 2 && args.im3hrl_cycles > 0; ++chunks) {
        alone.im3hrl[chunks].Add(args.im3hrl_cycles, 1, nullptr, chunks == 1);
      }
    }
    team->Barrier();
    data_mode(true, shared);
    data_mode(false, messages);
  }
  const UpdatePair update = Im3hrlUpdateAloneAndShared(args, *team, reps);
  // Trial-parallel mode's share-out: every rank runs a whole trial of its own at once (rank 0's
  // alone took t1 above). Throughput ratio: K trials in the slowest rank's time against one in t1.
  team->Barrier();
  Eigen::VectorXf own_trial;
  const double own = TrialSeconds(args.cycles, 1, nullptr, &own_trial);
  std::vector<char> all;
  std::vector<size_t> sizes;
  team->AllGather(&own, sizeof(own), all, sizes);
  double slowest = 0;
  for (int r = 0; r < ranks; ++r) {
    double t = 0;
    std::memcpy(&t, all.data() + sizeof(double) * r, sizeof(t));
    slowest = std::max(slowest, t);
  }
  if (!root) return 0;
  const double param_bytes =
      4.0 * (setup.ddpg->actor().num_params() + setup.ddpg->critic().num_params());
  bool same =
      ReportMpi(args, ranks, team->machines(), reps, param_bytes, alone, shared, messages, slowest);
  if (args.im3hrl_cycles > 0) {
    const bool im3hrl_same = ReportIm3hrl(
        args, "1 rank", std::to_string(ranks) + " ranks (shared memory)",
        "mpi_" + std::to_string(ranks) + "rank_im3hrl_speedup", alone.im3hrl, shared.im3hrl);
    const bool update_same = ReportIm3hrlUpdate(
        "1 rank", std::to_string(ranks) + " ranks (shared memory)",
        "mpi_" + std::to_string(ranks) + "rank_im3hrl_update_speedup", update.alone, update.all,
        update.active, SameBits(update.alone_params, update.all_params));
    same = same && im3hrl_same && update_same;
    PrintIm3hrlBreakdown(reps);
  }
  return same ? 0 : 1;
}

}  // namespace im3hrl::experiments
