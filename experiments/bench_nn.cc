#include "experiments/bench_nn.h"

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
#include "algorithms/nn/mlp.h"
#include "algorithms/replay/transition_columns.h"
#include "engine/build_info.h"
#include "engine/rng.h"
#include "experiments/commands.h"

#ifndef IM3HRL_TORCH_BENCH_PATH
#define IM3HRL_TORCH_BENCH_PATH ""
#endif

namespace im3hrl::experiments {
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
  std::sort(times.begin(), times.end());
  return times[times.size() / 2];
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

}  // namespace

int BenchNnCommand(const BenchNnArgs& args) {
  const int reps = std::max(1, args.repetitions);
  engine::Rng rng(1, "bench_nn");
  const int batch = 256;

  // Single-core float GEMM on the kernel and packing path the networks use.
  const Eigen::MatrixXf a = Uniform(256, 256, rng), b = Uniform(256, 256, rng);
  Eigen::MatrixXf c = Eigen::MatrixXf::Zero(256, 256);
  algorithms::nn::GemmWorkspace gemm;
  const double gemm_us = MedianMicros(
      [&] { gemm.AddProduct(a, algorithms::nn::Op::kNone, b, algorithms::nn::Op::kNone, c); }, 200,
      reps);
  const double gemm_gflops = 2.0 * 256 * 256 * 256 / gemm_us / 1e3;

  // MLP forward + backward, the actor's shape at 8 modules.
  const std::vector<int> widths = {96, 256, 256, 256, 4};
  algorithms::nn::Mlp mlp(
      {widths, algorithms::nn::Activation::kRelu, algorithms::nn::Activation::kLinear});
  mlp.InitGlorotUniform(rng);
  const Eigen::MatrixXf x = Uniform(96, batch, rng), grad = Uniform(4, batch, rng);
  const double mlp_us = MedianMicros(
      [&] {
        mlp.ZeroGradients();
        mlp.Forward(x);
        mlp.Backward(grad);
      },
      50, reps);
  const double mlp_gflops = FwdBwdFlops(widths, batch) / mlp_us / 1e3;

  // Full DDPG update at the 8-module sizes (obs 64, descriptor 8, goal 24, action 4).
  const algorithms::learners::DdpgDims dims{64, 8, 24, 4};
  algorithms::learners::Ddpg ddpg(algorithms::learners::DdpgConfig{}, dims, rng);
  algorithms::replay::TransitionColumns ddpg_batch;
  ddpg_batch.Resize(dims.obs, dims.goal, dims.descriptor, dims.action, batch);
  ddpg_batch.o = Uniform(64, batch, rng);
  ddpg_batch.o2 = Uniform(64, batch, rng);
  ddpg_batch.g = Uniform(24, batch, rng);
  ddpg_batch.descriptor.setZero();
  ddpg_batch.descriptor.row(0).setOnes();
  ddpg_batch.u = Uniform(4, batch, rng);
  ddpg_batch.r.setConstant(-1.0f);
  ddpg.UpdateNormalizers(ddpg_batch.o, ddpg_batch.g);
  const double ddpg_us = MedianMicros([&] { ddpg.Update(ddpg_batch, 1); }, 10, reps);
  float action[4];
  const double act_us = MedianMicros(
      [&] {
        ddpg.Act(ddpg_batch.o.col(0).data(), ddpg_batch.descriptor.col(0).data(),
                 ddpg_batch.g.col(0).data(), action);
      },
      2000, reps);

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

  std::printf("im3hrl bench nn — one core, float32, median of %d repetitions\n", reps);
  std::printf("build: isa=%s, %s; %s\n", engine::GetBuildInfo().isa, engine::GetBuildInfo().flags,
              engine::CpuModel().c_str());
  std::printf("%-44s %12s %12s %8s\n", "workload", "ours", "libtorch", "speedup");
  auto row = [](const char* name, double ours, double reference, const char* unit) {
    if (reference > 0) {
      std::printf("%-44s %9.1f %-2s %9.1f %-2s %7.2fx\n", name, ours, unit, reference, unit,
                  reference / ours);
    } else {
      std::printf("%-44s %9.1f %-2s %12s %8s\n", name, ours, unit, "-", "-");
    }
  };
  row("GEMM 256x256x256", gemm_us, 0, "us");
  row("MLP 96-256-256-256-4 fwd+bwd, batch 256", mlp_us, torch_mlp, "us");
  row("DDPG update (8 modules), batch 256", ddpg_us, torch_ddpg, "us");
  row("actor, one sample", act_us, 0, "us");
  std::printf("GEMM %.1f GFLOP/s; MLP %.1f GFLOP/s = %.0f %% of GEMM\n", gemm_gflops, mlp_gflops,
              100 * mlp_gflops / gemm_gflops);
  if (!torch.empty()) {
    std::printf("libtorch: 1 thread, OpenBLAS core %s (set OPENBLAS_CORETYPE to choose)\n",
                blas_core.c_str());
  }
  if (!note.empty()) std::printf("note: %s\n", note.c_str());

  BenchLine("gemm_256", gemm_gflops, 0, "GFLOP/s");
  BenchLine("mlp_fwd_bwd", mlp_us, torch_mlp, "us");
  BenchLine("mlp_fwd_bwd_gflops", mlp_gflops, 0, "GFLOP/s");
  BenchLine("gemm_fraction", mlp_gflops / gemm_gflops, 0, "fraction");
  BenchLine("ddpg_update", ddpg_us, torch_ddpg, "us");
  BenchLine("act_one", act_us, 0, "us");
  return kExitOk;
}

}  // namespace im3hrl::experiments
