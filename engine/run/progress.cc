#include "engine/run/progress.h"

#include <cmath>
#include <cstdio>

namespace im3hrl::engine {

std::string FormatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long total = static_cast<long>(seconds + 0.5);
  char buffer[32];
  if (total >= 3600) {
    std::snprintf(buffer, sizeof(buffer), "%ld:%02ld:%02ld", total / 3600, (total / 60) % 60,
                  total % 60);
  } else {
    std::snprintf(buffer, sizeof(buffer), "%ld:%02ld", total / 60, total % 60);
  }
  return buffer;
}

Progress::Progress(std::ostream& out, bool live, int64_t total_episodes, int total_trials)
    : out_(out),
      live_(live),
      total_episodes_(total_episodes),
      total_trials_(total_trials),
      start_(std::chrono::steady_clock::now()),
      last_print_(start_) {}

std::string Progress::StatusLine(int64_t episodes_done, int trials_done) const {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::string eta = "?";
  if (episodes_done > 0 && total_episodes_ > 0) {
    eta = FormatDuration(elapsed * static_cast<double>(total_episodes_ - episodes_done) /
                         static_cast<double>(episodes_done));
  }
  char buffer[256];
  std::snprintf(buffer, sizeof(buffer), "trials %d/%d  episodes %lld/%lld  elapsed %s  ETA %s",
                trials_done, total_trials_, static_cast<long long>(episodes_done),
                static_cast<long long>(total_episodes_), FormatDuration(elapsed).c_str(),
                eta.c_str());
  return buffer;
}

void Progress::Update(int64_t episodes_done, int trials_done, const std::string& event,
                      bool force) {
  const auto now = std::chrono::steady_clock::now();
  if (!force && printed_ && now - last_print_ < std::chrono::seconds(1)) return;
  last_print_ = now;
  printed_ = true;
  if (live_) {
    out_ << "\r\033[K" << StatusLine(episodes_done, trials_done);
    if (!event.empty()) out_ << "  | " << event;
    out_.flush();
    line_open_ = true;
  } else {
    out_ << StatusLine(episodes_done, trials_done);
    if (!event.empty()) out_ << "  | " << event;
    out_ << "\n";
    out_.flush();
  }
}

void Progress::Message(const std::string& line) {
  if (line_open_) out_ << "\r\033[K";
  line_open_ = false;
  out_ << line << "\n";
  out_.flush();
}

void Progress::Finish(int64_t episodes_done, int trials_done) {
  if (line_open_) out_ << "\r\033[K";
  line_open_ = false;
  out_ << StatusLine(episodes_done, trials_done) << "\n";
  out_.flush();
}

}  // namespace im3hrl::engine
