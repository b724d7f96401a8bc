// engine/core/episode.h — one finished episode, as the trial loop hands it to the agent.
// Arrays are row-major float32: obs and ag have T+1 rows (reset state included), goal and actions
// T rows. goal holds the full modular goal vector of every step after the step (the Stack goal
// moves with cube 2), zero outside the active module's slot.
#pragma once

#include <cstdint>
#include <vector>

namespace im3hrl::engine {

struct Episode {
  int64_t index = 0;             // training-episode counter at the start of this episode
  int module = 0;                // the module pursued
  bool self_evaluation = false;  // noise-free rollout whose outcome fed the competence queues
  bool success = false;          // the reward of the last step is 0 (reference: success at t = T)
  int steps = 0;                 // T
  std::vector<float> obs;        // (T+1) x obs_dim
  std::vector<float> ag;         // (T+1) x ag_dim
  std::vector<float> goal;       // T x goal_dim (modular vector): the goal pursued
  // The env's goal for the module at reset (that module's goal_dim values). It differs from the
  // pursued goal when the agent chose its own (Agent::ChooseGoal returned true: `goal_chosen`).
  std::vector<float> env_goal;
  bool goal_chosen = false;
  std::vector<float> chosen_goal;  // the goal the agent chose, as chosen (before any tracking)
  std::vector<float> actions;      // T x action_dim
};

}  // namespace im3hrl::engine
