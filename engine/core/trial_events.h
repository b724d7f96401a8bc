// engine/core/trial_events.h — what a running trial emits: its evaluation rows, curriculum
// states and train/ metrics, through a TrialObserver (the result writer is one; tests record
// them). Here, below both the trial loop and the result files, so that neither includes the other.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/core/agent.h"

namespace im3hrl::engine {

struct EvaluationRow {
  int epoch = -1;                 // -1: before training
  int64_t episode = 0;            // training episodes so far
  int64_t env_steps = 0;          // training env steps so far
  std::vector<float> success;     // per module (NaN if a module had no episode)
  std::vector<int32_t> episodes;  // evaluation episodes per module
  float success_achievable = 0;   // mean over achievable modules
};

class TrialObserver {
 public:
  virtual ~TrialObserver() = default;
  virtual void OnEvaluation(const EvaluationRow& row) = 0;
  virtual void OnCurriculum(int64_t episode, const CurriculumState& state) = 0;
  virtual void OnTrain(int64_t episode, const std::vector<float>& metrics) = 0;
  virtual void OnCycle(int64_t /*episodes_done*/) {}
  // Polled between cycles: true asks the trial to stop early (the run is being interrupted).
  virtual bool StopRequested() const { return false; }
};

}  // namespace im3hrl::engine
