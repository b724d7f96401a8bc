#include "experiments/bench/bench_nn.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "algorithms/learners/ddpg.h"
#include "algorithms/nn/gemm.h"
#include "algorithms/nn/gemm_config.h"
#include "algorithms/nn/mlp.h"
#include "algorithms/replay/transition_columns.h"
#include "engine/core/build_info.h"
#include "engine/core/exit_codes.h"
#include "engine/core/rng.h"
#include "experiments/bench/median.h"

#ifndef IM3HRL_TORCH_BENCH_PATH
#define IM3HRL_TORCH_BENCH_PATH ""
#endif

namespace im3hrl::experiments {

using engine::kExitOk;
namespace {

using Clock = std::chrono::steady_clock;

// Median over `repetitions` of the mean time (µs) of `iterations` calls, after 3 warm-up calls.
template <typename F>
double MedianMicros(F&& f, int iterations, int repetitions) {
  for (int i = 0; i < 3; ++i) f();
  std::vector<double> times;
  for (int r = 0; r < repetitions; ++r) {
    const auto start = Clock::now();
    for (int i = 0; i < iterations; ++i) f();
    times.push_back(std::chrono::duration<double, std::micro>(Clock::now() - start).count() /
                    iterations);
  }
  return Median(times);
}

Eigen::MatrixXf Uniform(int rows, int cols, engine::Rng& rng) {
  Eigen::MatrixXf m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.Uniform(-1, 1));
  return m;
}

// FLOPs of forward+backward for widths w at batch b: forward and dW for every layer, dX for all
// but the first (no input gradient), 2 FLOPs per multiply-add.
double FwdBwdFlops(const std::vector<int>& w, int b) {
  double flops = 0;
  for (size_t l = 0; l + 1 < w.size(); ++l) {
    const double layer = 2.0 * b * w[l] * w[l + 1];
    flops += (l == 0 ? 2 : 3) * layer;
  }
  return flops;
}

// Runs the libtorch program and returns its "TORCH <name> <µs>" lines.
// OpenBLAS (under libtorch) picks its kernels at run time; OPENBLAS_VERBOSE=2 makes it print the
// chosen core ("Core: Haswell"), which decides AVX2 vs AVX-512 and so the reference's speed.
std::map<std::string, double> RunTorchBench(const std::string& path, int repetitions,
                                            std::string* blas_core, std::string* note) {
  std::map<std::string, double> results;
  if (path.empty() || !std::filesystem::exists(path)) {
    *note = "libtorch benchmark not found (" + (path.empty() ? std::string("not built") : path) +
            "); install libtorch-dev and rebuild, or pass --torch-bench";
    return results;
  }
  // One thread for libtorch's intra-op pool and for OpenBLAS/OpenMP underneath it.
  const std::string command =
      "OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 OPENBLAS_VERBOSE=2 '" + path +
      "' " + std::to_string(repetitions) + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) {
    *note = "could not run " + path;
    return results;
  }
  char line[512];
  while (std::fgets(line, sizeof(line), pipe) != nullptr) {
    std::istringstream in(line);
    std::string tag, name;
    double value = 0;
    if (!(in >> tag)) continue;
    if (tag == "Core:") {
      in >> *blas_core;
    } else if (tag == "TORCH" && in >> name >> value) {
      results[name] = value;
    }
  }
  if (pclose(pipe) != 0) *note = path + " failed";
  return results;
}

void BenchLine(const std::string& metric, double ours, double reference, const char* unit) {
  if (reference > 0) {
    std::printf("BENCH %s ours=%.4g reference=%.4g ratio=%.3f unit=%s\n", metric.c_str(), ours,
                reference, reference / ours, unit);
  } else {
    std::printf("BENCH %s ours=%.4g reference=- ratio=- unit=%s\n", metric.c_str(), ours, unit);
  }
}

// The figures of one GEMM backend and precision, all with the same seeds and inputs.
struct NetFigures {
  double gemm_gflops = 0;    // 256×256×256
  double mlp_us = 0;         // 96→256³→4 forward + backward, batch 256
  double ddpg_us = 0;        // one DDPG update, batch 256, 1 worker
  double ddpg_paper_us = 0;  // one DDPG update, batch 19 × 256, 19 workers (the paper's size)
  double act_us = 0;         // Act for one observation (always fp32 on Eigen)
  std::string kernel;        // the kernel the 256³ product ran on
};

constexpr int kBatch = 256;
constexpr int kPaperWorkers = 19;
const std::vector<int> kMlpWidths = {96, 256, 256, 256, 4};

algorithms::replay::TransitionColumns DdpgBatch(const algorithms::learners::DdpgDims& dims,
                                                int batch, engine::Rng& rng) {
  algorithms::replay::TransitionColumns columns;
  columns.Resize(dims.obs, dims.goal, dims.descriptor, dims.action, batch);
  columns.o = Uniform(dims.obs, batch, rng);
  columns.o2 = Uniform(dims.obs, batch, rng);
  columns.g = Uniform(dims.goal, batch, rng);
  columns.descriptor.setZero();
  columns.descriptor.row(0).setOnes();
  columns.u = Uniform(dims.action, batch, rng);
  columns.r.setConstant(-1.0f);
  return columns;
}

NetFigures Measure(const algorithms::nn::GemmConfig& gemm_config, int reps) {
  namespace nn = algorithms::nn;
  NetFigures f;
  engine::Rng rng(1, "bench_nn");
  const Eigen::MatrixXf a = Uniform(256, 256, rng), b = Uniform(256, 256, rng);
  Eigen::MatrixXf c = Eigen::MatrixXf::Zero(256, 256);
  nn::GemmWorkspace gemm(gemm_config);
  const double gemm_us =
      MedianMicros([&] { gemm.AddProduct(a, nn::Op::kNone, b, nn::Op::kNone, c); }, 200, reps);
  f.gemm_gflops = 2.0 * 256 * 256 * 256 / gemm_us / 1e3;
  f.kernel = gemm.last_kernel();

  nn::Mlp mlp({kMlpWidths, nn::Activation::kRelu, nn::Activation::kLinear}, gemm_config);
  mlp.InitGlorotUniform(rng);
  const Eigen::MatrixXf x = Uniform(96, kBatch, rng), grad = Uniform(4, kBatch, rng);
  f.mlp_us = MedianMicros(
      [&] {
        mlp.ZeroGradients();
        mlp.Forward(x);
        mlp.Backward(grad);
      },
      50, reps);

  // Full DDPG update at the 8-module sizes (obs 64, descriptor 8, goal 24, action 4).
  const algorithms::learners::DdpgDims dims{64, 8, 24, 4};
  algorithms::learners::DdpgConfig config;
  config.nn.backend = gemm_config.backend;
  config.nn.precision = gemm_config.precision;
  algorithms::learners::Ddpg ddpg(config, dims, rng);
  algorithms::replay::TransitionColumns batch = DdpgBatch(dims, kBatch, rng);
  ddpg.UpdateNormalizers(batch.o, batch.g);
  f.ddpg_us = MedianMicros([&] { ddpg.Update(batch, 1); }, 10, reps);
  float action[4];
  f.act_us = MedianMicros(
      [&] {
        ddpg.Act(batch.o.col(0).data(), batch.descriptor.col(0).data(), batch.g.col(0).data(),
                 action);
      },
      2000, reps);
  algorithms::replay::TransitionColumns paper = DdpgBatch(dims, kPaperWorkers * kBatch, rng);
  f.ddpg_paper_us = MedianMicros([&] { ddpg.Update(paper, kPaperWorkers); }, 2, reps);
  return f;
}

// Hours of network updates in one paper-scale trial (a projection, not a measurement): the
// paper spec's cycles × its updates per cycle × one measured update of 19 × 256.
double PaperTrialUpdateHours(const BenchNnArgs& args, double update_us) {
  return static_cast<double>(args.paper_cycles) * args.paper_updates * update_us / 3.6e9;
}

std::string Suffix(const algorithms::nn::GemmConfig& config) {
  return std::string(algorithms::nn::BackendName(config.backend)) + "_" +
         algorithms::nn::PrecisionName(config.precision);
}

// libtorch's figures for the same workloads (0: not measured).
struct TorchFigures {
  double mlp = 0, ddpg = 0, paper = 0;
};

// The BENCH lines: unsuffixed for the default backend (eigen, fp32), then one set per backend.
void PrintBenchLines(const BenchNnArgs& args,
                     const std::vector<algorithms::nn::GemmConfig>& configs,
                     const std::vector<NetFigures>& figures, double mlp_flops,
                     const TorchFigures& torch) {
  const double torch_mlp = torch.mlp, torch_ddpg = torch.ddpg, torch_paper = torch.paper;
  // The unsuffixed lines keep meaning the default backend (eigen, fp32).
  const double mlp_gflops = mlp_flops / figures[0].mlp_us / 1e3;
  BenchLine("gemm_256", figures[0].gemm_gflops, 0, "GFLOP/s");
  BenchLine("mlp_fwd_bwd", figures[0].mlp_us, torch_mlp, "us");
  BenchLine("mlp_fwd_bwd_gflops", mlp_gflops, 0, "GFLOP/s");
  BenchLine("gemm_fraction", mlp_gflops / figures[0].gemm_gflops, 0, "fraction");
  BenchLine("ddpg_update", figures[0].ddpg_us, torch_ddpg, "us");
  BenchLine("act_one", figures[0].act_us, 0, "us");
  for (size_t i = 0; i < configs.size(); ++i) {
    const std::string suffix = Suffix(configs[i]);
    BenchLine("mlp_fwd_bwd_" + suffix, figures[i].mlp_us, torch_mlp, "us");
    BenchLine("ddpg_update_" + suffix, figures[i].ddpg_us, torch_ddpg, "us");
    BenchLine("ddpg_update_paper_" + suffix, figures[i].ddpg_paper_us, torch_paper, "us");
    BenchLine("paper_trial_update_hours_" + suffix,
              PaperTrialUpdateHours(args, figures[i].ddpg_paper_us),
              torch_paper > 0 ? PaperTrialUpdateHours(args, torch_paper) : 0, "h");
  }
  if (configs.size() == 3) {
    const NetFigures& fp32 = figures[1];
    const NetFigures& bf16 = figures[2];
    // The best fp32 GEMM rate this machine gives us: oneDNN's, beside Eigen's gemm_256.
    const double best = std::max(fp32.gemm_gflops, figures[0].gemm_gflops);
    BenchLine("gemm_best_fp32", best, 0, "GFLOP/s");
    BenchLine("mlp_fraction_of_best_fp32", mlp_flops / fp32.mlp_us / 1e3 / best, 0, "fraction");
    std::printf("BENCH bf16_speedup ours=%.4g reference=%.4g ratio=%.3f unit=us\n", bf16.mlp_us,
                fp32.mlp_us, fp32.mlp_us / bf16.mlp_us);
    std::printf("BENCH bf16_speedup_paper_update ours=%.4g reference=%.4g ratio=%.3f unit=us\n",
                bf16.ddpg_paper_us, fp32.ddpg_paper_us, fp32.ddpg_paper_us / bf16.ddpg_paper_us);
  }
}

}  // namespace

int BenchNnCommand(const BenchNnArgs& args) {
  namespace nn = algorithms::nn;
  const int reps = std::max(1, args.repetitions);
  std::vector<nn::GemmConfig> configs = {{nn::GemmBackend::kEigen, nn::Precision::kFp32}};
  if (nn::OneDnnAvailable()) {
    configs.push_back({nn::GemmBackend::kOneDnn, nn::Precision::kFp32});
    configs.push_back({nn::GemmBackend::kOneDnn, nn::Precision::kBf16});
  }
  std::vector<NetFigures> figures;
  for (const nn::GemmConfig& config : configs) figures.push_back(Measure(config, reps));
  const NetFigures& eigen = figures[0];

  std::string note, blas_core = "default";
  const std::string torch_path =
      args.torch_bench.empty() ? std::string(IM3HRL_TORCH_BENCH_PATH) : args.torch_bench;
  const std::map<std::string, double> torch = RunTorchBench(torch_path, reps, &blas_core, &note);
  auto torch_value = [&](const std::string& name) {
    const auto it = torch.find(name);
    return it == torch.end() ? 0.0 : it->second;
  };
  const double torch_mlp = torch_value("mlp_fwd_bwd");
  const double torch_ddpg = torch_value("ddpg_update");
  const double torch_paper = torch_value("ddpg_update_paper");
  const double mlp_flops = FwdBwdFlops(kMlpWidths, kBatch);

  std::printf("im3hrl bench nn — one core, median of %d repetitions\n", reps);
  std::printf("build: isa=%s, %s; %s\n", engine::GetBuildInfo().isa, engine::GetBuildInfo().flags,
              engine::CpuModel().c_str());
  std::printf("%s\n", nn::OneDnnDescription().c_str());
  std::printf("%-44s %12s %12s %8s\n", "workload", "ours", "libtorch", "speedup");
  auto row = [](const std::string& name, double ours, double reference, const char* unit) {
    if (reference > 0) {
      std::printf("%-44s %9.1f %-2s %9.1f %-2s %7.2fx\n", name.c_str(), ours, unit, reference, unit,
                  reference / ours);
    } else {
      std::printf("%-44s %9.1f %-2s %12s %8s\n", name.c_str(), ours, unit, "-", "-");
    }
  };
  for (size_t i = 0; i < configs.size(); ++i) {
    const NetFigures& f = figures[i];
    const std::string tag = " [" + Suffix(configs[i]) + "]";
    std::printf("%-44s %9.1f GFLOP/s (%s)\n", ("GEMM 256x256x256" + tag).c_str(), f.gemm_gflops,
                f.kernel.c_str());
    row("MLP 96-256-256-256-4 fwd+bwd, b 256" + tag, f.mlp_us, torch_mlp, "us");
    row("DDPG update (8 modules), b 256" + tag, f.ddpg_us, torch_ddpg, "us");
    row("DDPG update, b 19x256 (paper)" + tag, f.ddpg_paper_us, torch_paper, "us");
    std::printf("  MLP %.1f GFLOP/s; paper-scale trial: %.1f h of updates (projection)\n",
                mlp_flops / f.mlp_us / 1e3, PaperTrialUpdateHours(args, f.ddpg_paper_us));
  }
  row("actor, one sample", eigen.act_us, 0, "us");
  if (torch_paper > 0) {
    std::printf("libtorch paper-scale trial: %.1f h of updates (projection)\n",
                PaperTrialUpdateHours(args, torch_paper));
  }
  if (!torch.empty()) {
    std::printf("libtorch: 1 thread, OpenBLAS core %s (set OPENBLAS_CORETYPE to choose)\n",
                blas_core.c_str());
  }
  if (!note.empty()) std::printf("note: %s\n", note.c_str());
  std::printf("projections: %lld cycles x %d updates per cycle%s%s\n",
              static_cast<long long>(args.paper_cycles), args.paper_updates,
              args.paper_spec.empty() ? "" : ", the schedule of ", args.paper_spec.c_str());

  PrintBenchLines(args, configs, figures, mlp_flops, {torch_mlp, torch_ddpg, torch_paper});
  return kExitOk;
}

}  // namespace im3hrl::experiments
