#include "db/records.h"

namespace flowarrest::db {

const std::vector<std::string> kMeasuredNames = {
    "phi", "mu",  "p",   "tau", "Z",   "ac",  "gdot", "I",   "sxx", "syy",
    "szz", "sxy", "sxz", "syz", "Axx", "Ayy", "Azz",  "Axy", "Axz", "Ayz"};

std::string to_string(RunStatus s) {
  switch (s) {
    case RunStatus::kQueued: return "queued";
    case RunStatus::kRunning: return "running";
    case RunStatus::kDone: return "done";
    case RunStatus::kFailed: return "failed";
    case RunStatus::kLost: return "lost";
  }
  return "unknown";
}

}  // namespace flowarrest::db
