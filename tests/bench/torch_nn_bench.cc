// tests/bench/torch_nn_bench.cc — the libtorch side of `im3hrl bench nn` (benchmark only).
// Built only when libtorch is installed; never a dependency of the engine. Runs the same two
// workloads as experiments/bench/bench_nn.cc on one thread and prints one line per workload:
//   TORCH mlp_fwd_bwd <median µs>      96→256→256→256→4 ReLU, batch 256, output gradient given
//   TORCH ddpg_update <median µs>      target, critic and actor gradients + two Adam steps
//   TORCH ddpg_update_paper <median µs>  the same at batch 19 × 256 (the paper's 19 workers)
// Usage: torch_nn_bench [repetitions]
#include <malloc.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace {

template <typename F>
double MedianMicros(F&& f, int iterations, int repetitions) {
  for (int i = 0; i < 3; ++i) f();  // warm-up: first-touch pages, allocator caches
  std::vector<double> times;
  for (int r = 0; r < repetitions; ++r) {
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < iterations; ++i) f();
    const auto stop = std::chrono::steady_clock::now();
    times.push_back(std::chrono::duration<double, std::micro>(stop - start).count() / iterations);
  }
  std::sort(times.begin(), times.end());
  return times[times.size() / 2];
}

torch::nn::Sequential MakeMlp(int in, int out) {
  return torch::nn::Sequential(
      torch::nn::Linear(in, 256), torch::nn::ReLU(), torch::nn::Linear(256, 256), torch::nn::ReLU(),
      torch::nn::Linear(256, 256), torch::nn::ReLU(), torch::nn::Linear(256, out));
}

// One DDPG update at the 8-module sizes (obs 64, descriptor 8, goal 24, action 4), µs.
double DdpgUpdateMicros(int batch, int iterations, int repetitions) {
  const int obs = 64, descriptor = 8, goal = 24, action = 4;
  const float gamma = 0.98f, clip_return = 50.0f, action_l2 = 1.0f, max_u = 1.0f;
  auto actor = MakeMlp(obs + descriptor + goal, action);
  auto critic = MakeMlp(obs + descriptor + goal + action, 1);
  auto target_actor = MakeMlp(obs + descriptor + goal, action);
  auto target_critic = MakeMlp(obs + descriptor + goal + action, 1);
  torch::optim::Adam actor_adam(actor->parameters(), torch::optim::AdamOptions(1e-3));
  torch::optim::Adam critic_adam(critic->parameters(), torch::optim::AdamOptions(1e-3));
  auto o = torch::randn({batch, obs}), o2 = torch::randn({batch, obs});
  auto g = torch::randn({batch, goal}), d = torch::zeros({batch, descriptor});
  auto u = torch::rand({batch, action}) * 2 - 1, r = -torch::ones({batch, 1});
  auto o_mean = torch::zeros({obs}), o_std = torch::ones({obs});
  auto g_mean = torch::zeros({goal}), g_std = torch::ones({goal});
  auto norm = [](const torch::Tensor& v, const torch::Tensor& mean, const torch::Tensor& std) {
    return ((v.clamp(-200, 200) - mean) / std).clamp(-5, 5);
  };
  std::vector<torch::Tensor> actor_params = actor->parameters();
  const double us = MedianMicros(
      [&] {
        auto state = torch::cat({norm(o, o_mean, o_std), d, norm(g, g_mean, g_std)}, 1);
        torch::Tensor y;
        {
          torch::NoGradGuard no_grad;
          auto next = torch::cat({norm(o2, o_mean, o_std), d, norm(g, g_mean, g_std)}, 1);
          auto pi_next = max_u * torch::tanh(target_actor->forward(next));
          auto q_next = target_critic->forward(torch::cat({next, pi_next / max_u}, 1));
          y = (r + gamma * q_next).clamp(-clip_return, 0.0f);
        }
        auto q = critic->forward(torch::cat({state, u / max_u}, 1));
        auto critic_loss = (q - y).pow(2).mean();
        auto pi = max_u * torch::tanh(actor->forward(state));
        auto q_pi = critic->forward(torch::cat({state, pi / max_u}, 1));
        auto actor_loss = -q_pi.mean() + action_l2 * (pi / max_u).pow(2).mean();
        // Both gradients at the current critic (the reference's order); the actor's through
        // the critic's input only, as ours.
        critic_adam.zero_grad();
        critic_loss.backward();
        auto actor_grads = torch::autograd::grad({actor_loss}, actor_params);
        for (size_t i = 0; i < actor_params.size(); ++i) {
          actor_params[i].mutable_grad() = actor_grads[i];
        }
        critic_adam.step();
        actor_adam.step();
      },
      iterations, repetitions);
  return us;
}

}  // namespace

int main(int argc, char** argv) {
  mallopt(M_MMAP_THRESHOLD,
          64 << 20);  // the same allocator settings as im3hrl (measured: docs/benchmarks.md)
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  torch::set_num_threads(1);
  torch::manual_seed(0);
  const int repetitions = argc > 1 ? std::atoi(argv[1]) : 7;
  const int batch = 256;

  {  // MLP forward + backward (parameter gradients; no input gradient at the first layer).
    auto mlp = MakeMlp(96, 4);
    auto x = torch::randn({batch, 96});
    auto grad = torch::randn({batch, 4});
    const double us = MedianMicros(
        [&] {
          for (auto& p : mlp->parameters()) {
            if (p.grad().defined()) p.grad().zero_();
          }
          auto y = mlp->forward(x);
          y.backward(grad);
        },
        50, repetitions);
    std::printf("TORCH mlp_fwd_bwd %.1f\n", us);
  }

  std::printf("TORCH ddpg_update %.1f\n", DdpgUpdateMicros(batch, 10, repetitions));
  // The paper-size update: 19 workers' minibatches of 256 as one batch (the same FLOPs).
  std::printf("TORCH ddpg_update_paper %.1f\n", DdpgUpdateMicros(19 * batch, 2, repetitions));
  return 0;
}
