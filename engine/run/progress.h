// engine/run/progress.h — what a run prints while it works.
// On a terminal: one live status line (trials done, episodes, ETA), redrawn at most once a
// second. In a pipe or CI log: a plain line per finished epoch, at most one per second (the last
// state is always printed when the run ends).
#pragma once

#include <chrono>
#include <cstdint>
#include <ostream>
#include <string>

namespace im3hrl::engine {

class Progress {
 public:
  Progress(std::ostream& out, bool live, int64_t total_episodes, int total_trials);
  // `event` describes what just happened ("CURIOUS/seed_0 epoch 3: success 0.42").
  void Update(int64_t episodes_done, int trials_done, const std::string& event, bool force = false);
  void Message(const std::string& line);  // printed as is, never throttled
  void Finish(int64_t episodes_done, int trials_done);

 private:
  std::string StatusLine(int64_t episodes_done, int trials_done) const;
  std::ostream& out_;
  bool live_;
  int64_t total_episodes_;
  int total_trials_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_print_;
  bool printed_ = false;
  bool line_open_ = false;
};

std::string FormatDuration(double seconds);  // "1:02:03" or "2:03"

}  // namespace im3hrl::engine
