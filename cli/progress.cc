#include "cli/progress.h"

#include <cstdio>
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

namespace flowarrest::cli {

ProgressReporter::ProgressReporter(bool enabled, double collision_time)
    : enabled_(enabled),
      terminal_(isatty(STDERR_FILENO) != 0),
      collision_time_(collision_time),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

void ProgressReporter::start(long first_step) {
  first_step_ = first_step;
  start_ = std::chrono::steady_clock::now();
}

void ProgressReporter::update(const Sample& s, long total_steps) {
  if (!enabled_ || total_steps <= 0) return;
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double fraction = static_cast<double>(s.step) / static_cast<double>(total_steps);
  // The pace of this process: steps done since it started, not since the run began.
  const long done = s.step - first_step_;
  const double eta =
      done > 0 ? elapsed * static_cast<double>(total_steps - s.step) / static_cast<double>(done) : 0;
  const std::string line = fmt::format(
      "step {}/{} ({:.0f}%)  t = {:.4g} t_c  phi = {:.4f}  Z = {:.3f}  p = {:.3e}  mu = {:.3f}  "
      "I = {:.2e}  ETA {:.0f} s",
      s.step, total_steps, 100 * fraction, s.time / collision_time_, s.phi, s.coordination,
      s.pressure, s.stress_ratio, s.inertial_number, eta);
  if (terminal_) {
    if (std::chrono::duration<double>(now - last_draw_).count() < 0.2 && s.step != total_steps) return;
    last_draw_ = now;
    std::fprintf(stderr, "\r\033[K%s", line.c_str());
    line_open_ = true;
    std::fflush(stderr);
  } else if (s.step >= next_log_step_) {
    spdlog::info("{}", line);
    next_log_step_ = s.step + std::max(1L, total_steps / 10);
  }
}

void ProgressReporter::finish() {
  if (line_open_) std::fprintf(stderr, "\n");
  line_open_ = false;
}

}  // namespace flowarrest::cli
