#pragma once
// Progress of a long run on stderr: a live line that rewrites itself on a terminal, and a
// plain log line every tenth of the run otherwise (logs, CI, batch jobs).
#include <chrono>

#include "engine/observables.h"

namespace flowarrest::cli {

class ProgressReporter {
 public:
  ProgressReporter(bool enabled, double collision_time);
  ~ProgressReporter() { finish(); }
  // The step this process starts stepping from (0, or a resumed checkpoint's): the ETA is
  // measured from there and then.
  void start(long first_step);
  void update(const Sample& s, long total_steps);
  // Ends the live line, so that what follows starts on a line of its own.
  void finish();

 private:
  bool enabled_;
  bool terminal_;
  bool line_open_ = false;
  double collision_time_;
  long next_log_step_ = 0;
  long first_step_ = 0;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace flowarrest::cli
