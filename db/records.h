#pragma once
// The plain records the results store reads and writes, apart from the Store itself, so that
// code can depend on them (the estimators, the reports) without the database.
#include <compare>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace flowarrest::db {

// The coordinates of a run in the phase diagram, stored in indexed columns.
struct RunCoordinates {
  double mu_s = 0;
  double stress_ratio = 0;
  double pressure = 0;
  std::int64_t n = 0;
  std::int64_t seed = 0;
};

// One flow/arrest boundary: the state points at one (mu_s, pressure, n), across stress ratios.
struct Boundary {
  double mu_s = 0, pressure = 0;
  std::int64_t n = 0;
  auto operator<=>(const Boundary&) const = default;
};

// A run to add: its identity, the config a worker is given, and where it lies.
struct PlannedRun {
  std::string hash;
  std::string spec_json;
  RunCoordinates at;
  std::string parent_hash;  // the run it starts from (a protocol path); empty for none
};

// Seeds that refinement added at a state point, and the design that chose them.
struct RefinementPoint {
  RunCoordinates at;   // seed: the first of them
  int seeds = 0;       // at.seed .. at.seed + seeds - 1
  int ordinal = 0;     // the how-manieth group the boundary's refinement added, from 0
  std::string design;  // bisection | likelihood
  std::string reason;  // what the design saw when it chose the point
};

enum class RunStatus { kQueued, kRunning, kDone, kFailed, kLost };
std::string to_string(RunStatus s);

struct RunRecord {
  std::int64_t id = 0;
  std::int64_t campaign_id = 0;
  std::string hash;
  std::string spec_json;
  RunCoordinates at;
  RunStatus status = RunStatus::kQueued;
  int attempts = 0;
  std::string error;
  std::string worker_host;
  std::int64_t worker_pid = 0;
};

// One steady-state observable: mean and standard error.
struct Measured {
  double mean = 0;
  double error = 0;
};

// The names of the measured observables, which are also the column names (name, name_err).
extern const std::vector<std::string> kMeasuredNames;  // phi mu p tau Z ac gdot I sxx ... Ayz

struct ResultRecord {
  std::string outcome;                   // arrest | flow | undecided | failed
  std::optional<double> t_arrest_tc;
  std::vector<Measured> measured;        // in kMeasuredNames order
  double strain = 0;
  std::int64_t steps = 0;
  double wall_seconds = 0;
  std::string summary_json;              // the run's whole summary.json
};

struct TimeseriesPoint {
  double time_tc, phi, mu, p, gdot, inertial_number, z;
  // Signed: the shear strain since the run's start, the xy stress and fabric components.
  double strain, sxy, axy, anisotropy;
};

// A state point (mu_s, stress_ratio, pressure, n) of a campaign, aggregated over its seeds.
struct StatePoint {
  RunCoordinates at;  // seed unused
  int runs = 0, done = 0, arrested = 0, flowing = 0, undecided = 0, failed = 0;
  // arrest | flow (every run) | failed (every run: no physical outcome) | mixed (otherwise) |
  // pending (not every run done).
  std::string outcome;
  // Over the done runs that did not fail: mean of the run means, and the standard error of
  // that mean (combining the runs' own errors and their scatter).
  std::vector<Measured> measured;  // in kMeasuredNames order
  std::optional<double> mean_t_arrest_tc;
};

struct CriticalValueRecord {
  double mu_s = 0, pressure = 0;
  std::int64_t n = 0;
  std::string name;              // mu_c, phi_c, Z_c, ac_c, phi_J, Z_J, mu_c_fit, ...
  std::optional<double> value;   // empty when unbracketed
  double error = 0;
  std::string bound;             // "" bracketed, or e.g. "> 0.45" / "< 0.1" when unbracketed
  std::string note;
  // The estimator: several store their estimates of the same name side by side.
  std::string method = "bracket";  // bracket | outcome_model | arrest_time
  // Confidence interval ends; empty = not given. An end the data do not bound is -inf/+inf.
  std::optional<double> low68{}, high68{}, low95{}, high95{};
  std::string settings{};  // the method's settings as compact JSON ("" for none)
};

struct StatusCounts {
  std::int64_t queued = 0, running = 0, done = 0, failed = 0, lost = 0;
};

// A done run as a child run finds its parent: its identity and how it ended.
struct DoneRun {
  std::string hash;
  std::string outcome;  // arrest | flow | undecided | failed
};

// A done run as the estimators see it: where it lies, what it did and how long it ran.
struct BoundaryRunRecord {
  RunCoordinates at;
  std::string outcome;  // arrest | flow | undecided
  std::optional<double> t_arrest_tc;
  // How long the run ran, in collision times: its steps times its summary's dt over its
  // collision_time; NaN when the summary lacks either.
  double duration_tc = 0;
  std::vector<Measured> measured;  // in kMeasuredNames order
};

}  // namespace flowarrest::db
