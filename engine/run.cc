#include "engine/run.h"

#include <sys/statvfs.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <spdlog/spdlog.h>

#include "engine/checkpoint.h"
#include "engine/final_state.h"
#include "engine/internal/binary_io.h"
#include "engine/internal/staged_judge.h"
#include "engine/internal/state_io.h"
#include "engine/lammps_data.h"
#include "engine/lammps_dump.h"
#include "engine/random_start.h"
#include "engine/run_judge.h"
#include "engine/version.h"

namespace flowarrest {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

SimulationParams simulation_params(const RunConfig& c) {
  SimulationParams p;
  p.contact = c.contact;
  p.dt = c.dt();
  p.skin = c.skin;
  p.protocol = c.protocol;
  return p;
}

constexpr const char* kTimeseriesHeader =
    "step,time,ke_trans,ke_rot,potential,contacts,sliding,Z,phi,volume,"
    "sxx,syy,szz,sxy,sxz,syz,p,tau,mu,Axx,Ayy,Azz,Axy,Axz,Ayz,ac,"
    "Dxx,Dyy,Dzz,Dxy,Dxz,Dyz,gdot,I,lx,ly,lz,xy,xz,yz,flips,neighbor_builds";

// Six components of a symmetric tensor, xx yy zz xy xz yz.
std::string tensor_columns(const Mat3& t) {
  return fmt::format("{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}", t(0, 0), t(1, 1), t(2, 2),
                     t(0, 1), t(0, 2), t(1, 2));
}

// `extra`: the columns a staged run adds, each with its leading comma.
void write_sample_row(std::ofstream& out, const Sample& s, const std::string& extra = "") {
  const Mat3 d = (s.velocity_gradient + s.velocity_gradient.transpose()) / 2;
  out << fmt::format(
      "{},{:.17g},{:.17g},{:.17g},{:.17g},{},{},{:.17g},{:.17g},{:.17g},{},{:.17g},{:.17g},"
      "{:.17g},{},{:.17g},{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{},"
      "{}{}\n",
      s.step, s.time, s.kinetic_translational, s.kinetic_rotational, s.potential, s.contacts,
      s.sliding, s.coordination, s.phi, s.volume, tensor_columns(s.stress), s.pressure,
      s.shear_stress, s.stress_ratio, tensor_columns(s.fabric), s.fabric_anisotropy,
      tensor_columns(d), s.strain_rate, s.inertial_number, s.lx, s.ly, s.lz, s.xy, s.xz, s.yz,
      s.flips, s.neighbor_builds, extra);
}

json tensor_json(const Mat3& t) {
  return {{"xx", t(0, 0)}, {"yy", t(1, 1)}, {"zz", t(2, 2)},
          {"xy", t(0, 1)}, {"xz", t(0, 2)}, {"yz", t(1, 2)}};
}

json sample_json(const Sample& s) {
  return {{"step", s.step},
          {"time", s.time},
          {"phi", s.phi},
          {"volume", s.volume},
          {"pressure", s.pressure},
          {"shear_stress", s.shear_stress},
          {"stress_ratio", s.stress_ratio},
          {"stress", tensor_json(s.stress)},
          {"contacts", s.contacts},
          {"sliding_contacts", s.sliding},
          {"Z", s.coordination},
          {"fabric", tensor_json(s.fabric)},
          {"fabric_anisotropy", s.fabric_anisotropy},
          {"strain_rate", s.strain_rate},
          {"inertial_number", s.inertial_number},
          {"kinetic_energy_translational", s.kinetic_translational},
          {"kinetic_energy_rotational", s.kinetic_rotational},
          {"potential_energy", s.potential},
          {"cell", {{"lx", s.lx}, {"ly", s.ly}, {"lz", s.lz},
                    {"xy", s.xy}, {"xz", s.xz}, {"yz", s.yz}}},
          {"flips", s.flips},
          {"neighbor_builds", s.neighbor_builds}};
}

// Why a write under `dir` failed, as an errno. A stream that failed some writes ago no longer
// holds the cause in errno, but a full disk still shows as one.
int write_error_number(const fs::path& dir) {
  const int error = errno;
  if (error == ENOSPC || error == EDQUOT) return error;
  struct statvfs disk {};
  if (::statvfs(dir.c_str(), &disk) == 0 && disk.f_bavail == 0) return ENOSPC;
  return error;
}

OutputError write_error(const fs::path& path, const char* what) {
  const int error = write_error_number(path.parent_path());
  return OutputError(fmt::format("{}: {}: {}", path.string(), what, std::strerror(error)), error);
}

std::ofstream open_output(const fs::path& path, std::ios::openmode mode = std::ios::trunc) {
  std::ofstream out(path, std::ios::out | mode);
  if (!out) throw write_error(path, "cannot open for writing");
  return out;
}

// A whole small file, or an OutputError: a file cut short by a full disk must not pass for
// a result.
void write_output(const fs::path& path, const std::string& text) {
  std::ofstream out = open_output(path);
  out << text;
  out.close();
  if (!out) throw write_error(path, "write failed");
}

// Whether a path exists; an OutputError naming it when that cannot be told (permissions).
bool output_path_exists(const fs::path& path) {
  std::error_code ec;
  const bool exists = fs::exists(path, ec);
  if (ec) throw OutputError(fmt::format("{}: cannot access: {}", path.string(), ec.message()));
  return exists;
}

void refuse_existing_output(const fs::path& out_dir, bool overwrite) {
  if (output_path_exists(out_dir) && !overwrite) {
    throw OutputError(fmt::format(
        "{}: output directory already exists (choose another --out, or --force to replace it)",
        out_dir.string()));
  }
}

fs::path prepare_partial_directory(const fs::path& out_dir, bool overwrite) {
  refuse_existing_output(out_dir, overwrite);
  const fs::path partial = partial_directory(out_dir);
  if (output_path_exists(partial / "checkpoint.bin") && !overwrite) {
    throw OutputError(fmt::format(
        "{}: holds the checkpoint of an interrupted run: continue it with --resume {}, or use "
        "--force to discard it",
        partial.string(), out_dir.string()));
  }
  std::error_code ec;
  fs::remove_all(partial, ec);
  if (ec) throw OutputError(fmt::format("{}: cannot remove: {}", partial.string(), ec.message()));
  if (!fs::create_directories(partial, ec) || ec) {
    throw OutputError(fmt::format("{}: cannot create directory: {}", partial.string(),
                                  ec ? ec.message() : "unknown error"),
                      ec.value());
  }
  return partial;
}

// DIR.partial becomes DIR; only then does its checkpoint go, so that a crash at any moment
// leaves either a resumable DIR.partial or the complete result (perhaps still holding a
// checkpoint, which is harmless).
void publish(const fs::path& partial, const fs::path& out_dir) {
  std::error_code ec;
  fs::remove_all(out_dir, ec);
  if (ec) throw OutputError(fmt::format("{}: cannot remove to replace it: {}", out_dir.string(), ec.message()));
  fs::rename(partial, out_dir, ec);
  if (ec) throw OutputError(fmt::format("{}: cannot rename into place: {}", out_dir.string(), ec.message()));
  fs::remove(out_dir / "checkpoint.bin", ec);
  if (ec) spdlog::warn("{}: cannot remove: {}", (out_dir / "checkpoint.bin").string(), ec.message());
}

// Everything a run writes and judges while it goes.
class RunRecorder {
 public:
  RunRecorder(const RunConfig& config, const fs::path& dir, const RunOptions& options)
      : config_(config),
        options_(options),
        dir_(dir),
        tc_(collision_time(config.contact)) {
    if (!config.stages.empty()) {
      stages_.emplace(config);
    } else if (std::holds_alternative<StressControlled>(config.protocol)) {
      judge_.emplace(config);
    }
  }

  void open_fresh() {
    series_ = open_output(dir_ / "timeseries.csv", std::ios::trunc);
    series_ << kTimeseriesHeader << (stages_ ? ",stage,p_a,stress_ratio_a" : "") << "\n";
    if (config_.dump_every > 0) dump_ = open_output(dir_ / "dump.lammpstrj", std::ios::trunc);
  }

  // Returns a failure reason when the dynamics cannot go on.
  std::optional<std::string> record(const Sample& s) {
    last_ = s;
    write_sample_row(series_, s, stage_columns(s.step));
    if (options_.on_sample) options_.on_sample(s, config_.steps);
    if (auto failure = dynamics_failure(s)) return failure;
    if (judge_) judge_->add(s);
    if (stages_) stages_->add(s);
    return std::nullopt;
  }
  // A staged run's applied stress during `step`, which it sets before the step.
  std::optional<AppliedStress> applied_stress(long step) const {
    if (!stages_ || stages_->finished()) return std::nullopt;
    return stages_->stress_at(step);
  }
  // Whether `step` must be sampled besides the cadence: a stage's last.
  bool must_sample(long step) const { return stages_ && stages_->ends_at(step); }
  nlohmann::json stages_json() const { return stages_ ? stages_->stages_json() : json(); }
  void maybe_dump(const Simulation& sim) {
    if (dump_.is_open() && sim.step_count() % config_.dump_every == 0) {
      write_lammps_dump(dump_, sim.step_count(), sim.particles(), sim.box());
    }
  }
  bool stop_early() const { return (judge_ && judge_->stop_early()) || (stages_ && stages_->finished()); }

  // The outputs so far are flushed, then the state that continues them is written. Valid
  // after any step: the tally level of a step changes only observables, never the trajectory,
  // and the last recorded sample is saved rather than recomputed on resume. Throws
  // OutputError when the outputs cannot be written and CheckpointError when the checkpoint
  // cannot (the previous checkpoint then stays valid).
  void write_checkpoint(const Simulation& sim) {
    flush_outputs();
    engine::internal::BinaryWriter w;
    w.put_string(kEngineVersion);
    w.put_string(config_identity(config_));
    w.put<std::uint64_t>(file_size(dir_ / "timeseries.csv"));
    w.put<std::uint64_t>(dump_.is_open() ? file_size(dir_ / "dump.lammpstrj") : 0);
    sim.save(w);
    if (judge_) judge_->save(w);
    else if (stages_) stages_->save(w);
    else save_unjudged(w);
    engine::internal::put_sample(w, last_);
    write_checkpoint_file(dir_ / "checkpoint.bin", w.bytes());
    has_checkpoint_ = true;
  }

  // Restores the simulation and this recorder, and cuts the outputs back to the checkpoint.
  void resume(Simulation& sim) {
    const fs::path path = dir_ / "checkpoint.bin";
    const std::string payload = read_checkpoint_file(path);
    engine::internal::BinaryReader r(payload);
    try {
      const std::string version = r.get_string();
      if (version != kEngineVersion) {
        throw CheckpointError(fmt::format("{}: refusing the checkpoint: written by engine {}, this is {}",
                                          path.string(), version, kEngineVersion));
      }
      if (r.get_string() != config_identity(config_)) {
        throw CheckpointError(fmt::format(
            "{}: refusing the checkpoint: it was written for another config than {}",
            path.string(), (dir_ / "config.json").string()));
      }
      const auto series_size = r.get<std::uint64_t>();
      const auto dump_size = r.get<std::uint64_t>();
      sim.restore(r);
      if (judge_) judge_->restore(r);
      else if (stages_) stages_->restore(r);
      else restore_unjudged(r);
      last_ = engine::internal::get_sample(r);
      if (!r.at_end()) throw engine::internal::TruncatedData("trailing data");
      reopen_truncated(dir_ / "timeseries.csv", series_size, series_);
      if (config_.dump_every > 0) reopen_truncated(dir_ / "dump.lammpstrj", dump_size, dump_);
    } catch (const engine::internal::TruncatedData& e) {
      throw CheckpointError(fmt::format("{}: refusing the checkpoint: {}", path.string(), e.what()));
    }
    has_checkpoint_ = true;
  }

  void finish(RunResult& r) {
    r.final = last_;
    if (!judge_ && !stages_) return;
    // A staged run's outcome is its last stage's, on that stage's clock.
    if (stages_) stages_->finish(last_, !r.failure.empty());
    const Judgement j = stages_ ? stages_->last_judgement() : judge_->judge(last_.time, !r.failure.empty());
    r.has_outcome = true;
    r.outcome = j.outcome;
    r.arrest_time = j.arrest_time;
    r.steady = j.steady;
  }
  void close() {
    flush_outputs();
    series_.close();
    if (dump_.is_open()) dump_.close();
  }
  bool has_checkpoint() const { return has_checkpoint_; }
  const fs::path& directory() const { return dir_; }
  double tc() const { return tc_; }

 private:
  // A run without an outcome keeps an empty judge's state in its checkpoint: one layout for
  // every protocol, the one checkpoints have always had.
  void save_unjudged(engine::internal::BinaryWriter& w) const {
    OutcomeDetector(config_.outcome, tc_).save(w);
    SteadyStateRecorder().save(w);
  }
  void restore_unjudged(engine::internal::BinaryReader& r) const {
    OutcomeDetector(config_.outcome, tc_).restore(r);
    SteadyStateRecorder().restore(r);
  }

  // The resolved config as the checkpoint's key: a checkpoint only resumes its own run.
  static std::string config_identity(const RunConfig& c) { return to_json(c).dump(); }
  static std::uint64_t file_size(const fs::path& p) {
    std::error_code ec;
    const std::uint64_t size = fs::file_size(p, ec);
    if (ec) throw CheckpointError(fmt::format("{}: cannot read its size: {}", p.string(), ec.message()));
    return size;
  }

  void flush_outputs() {
    series_.flush();
    if (dump_.is_open()) dump_.flush();
    if (!series_) throw write_error(dir_ / "timeseries.csv", "write failed");
    if (dump_.is_open() && !dump_) throw write_error(dir_ / "dump.lammpstrj", "write failed");
  }
  void reopen_truncated(const fs::path& path, std::uint64_t size, std::ofstream& out) {
    std::error_code ec;
    const std::uint64_t actual = fs::file_size(path, ec);
    if (ec) throw CheckpointError(fmt::format("{}: cannot resume: {}", path.string(), ec.message()));
    if (actual < size) {
      throw CheckpointError(fmt::format("{}: shorter than the checkpoint records; cannot resume", path.string()));
    }
    fs::resize_file(path, size, ec);
    if (ec) throw OutputError(fmt::format("{}: cannot truncate: {}", path.string(), ec.message()));
    out = open_output(path, std::ios::app);
  }

  const RunConfig& config_;
  const RunOptions& options_;
  fs::path dir_;
  double tc_;
  // The stage, p_a and tau_a/p_a of a staged run's sample, for its time series row.
  std::string stage_columns(long step) const {
    if (!stages_) return "";
    const AppliedStress a = stages_->stress_of_sample(step);
    return fmt::format(",{},{:.17g},{:.17g}", stages_->stage_of_sample(), a.pressure, a.stress_ratio);
  }

  std::optional<RunJudge> judge_;  // stress control only, unstaged
  std::optional<engine::internal::StagedJudge> stages_;  // stress control in stages
  std::ofstream series_, dump_;
  Sample last_;
  bool has_checkpoint_ = false;
};

// When the next checkpoint is due: by steps and by wall time, at sample steps.
class CheckpointClock {
 public:
  explicit CheckpointClock(const RunConfig& c)
      : every_steps_(c.checkpoint_every), every_seconds_(c.checkpoint_every_seconds),
        last_(std::chrono::steady_clock::now()) {}
  bool due(long step) const {
    if (every_steps_ > 0 && step - last_step_ >= every_steps_) return true;
    return every_seconds_ > 0 &&
           std::chrono::duration<double>(std::chrono::steady_clock::now() - last_).count() >= every_seconds_;
  }
  void reset(long step) {
    last_step_ = step;
    last_ = std::chrono::steady_clock::now();
  }

 private:
  long every_steps_;
  double every_seconds_;
  long last_step_ = 0;
  std::chrono::steady_clock::time_point last_;
};

json summary_json(const RunConfig& config, const Simulation& sim, const RunResult& r, double tc,
                  const json& stages) {
  json j = {{"engine_version", kEngineVersion},
            {"status", r.failure.empty() ? "completed" : "failed"},
            {"protocol", protocol_name(config.protocol)},
            {"N", sim.particles().size()},
            {"steps", r.steps},
            {"steps_configured", config.steps},
            {"dt", sim.params().dt},
            {"collision_time", tc},
            {"total_strain", sim.accumulated_strain()},
            {"final", sample_json(r.final)},
            {"wall_seconds", r.wall_seconds},
            {"particle_steps_per_second", r.particle_steps_per_second},
            {"memory_bytes_per_particle",
             static_cast<double>(sim.memory_bytes()) / static_cast<double>(sim.particles().size())}};
  if (!r.failure.empty()) j["failure"] = r.failure;
  if (r.has_outcome) {
    j.update(judgement_json({r.outcome, r.arrest_time, r.steady}, tc));
  }
  if (!stages.is_null()) j["stages"] = stages;
  return j;
}

// Coincident atoms (r = 0) give NaN forces at once, and a run would only record a failure.
void check_initial_forces(const Simulation& sim, const std::string& path) {
  const Particles& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (const auto* column : {&p.fx, &p.fy, &p.fz, &p.tx, &p.ty, &p.tz}) {
      if (!std::isfinite((*column)[i])) {
        throw DataFileError(fmt::format(
            "{}: atoms: the initial force on atom {} is not finite (it coincides with another "
            "atom, or overlaps it deeply)",
            path, p.id[i]));
      }
    }
  }
  const ContactTally& t = sim.last_tally();
  if (!t.virial.allFinite() || !std::isfinite(t.potential_energy)) {
    throw DataFileError(fmt::format(
        "{}: atoms: the initial state has non-finite forces (coincident or deeply overlapping "
        "atoms)",
        path));
  }
}

}  // namespace

namespace {

// The parent's final state, still the one the config was resolved against.
FinalState parent_final_state(const RunStart& start) {
  FinalState state = read_final_state(start.path);
  if (state.checksum != start.parent) {
    throw RunStartError(fmt::format("{}: its final state is now {}, not the parent {} this run was configured with",
                                    start.path, state.checksum, start.parent));
  }
  return state;
}

RunStartError not_a_saved_state(const RunStart& start, const std::exception& e) {
  return RunStartError(fmt::format("{}: {}: not a saved state ({})", start.path, kFinalStateFileName, e.what()));
}

SystemState parent_system(const RunStart& start, const std::string& saved) {
  try {
    return Simulation::saved_system(saved);
  } catch (const engine::internal::TruncatedData& e) {
    throw not_a_saved_state(start, e);
  }
}

// The parent's state, continued under the child's own config.
Simulation continued_run(const RunConfig& config, const RunStart& start, SystemState state, const std::string& saved) {
  Simulation sim(std::move(state.particles), state.box, simulation_params(config));
  try {
    sim.restore_as_new_run(saved);
  } catch (const engine::internal::TruncatedData& e) {
    throw not_a_saved_state(start, e);
  }
  return sim;
}

}  // namespace

SystemState initial_state(const RunConfig& config) {
  return std::visit(
      [&](const auto& start) {
        using T = std::decay_t<decltype(start)>;
        if constexpr (std::is_same_v<T, RandomStartSpec>) {
          RandomStart s = make_random_start(start);
          return SystemState{std::move(s.particles), s.box};
        } else if constexpr (std::is_same_v<T, RunStart>) {
          return parent_system(start, parent_final_state(start).simulation);
        } else {
          SystemState s = read_lammps_data(start.path);
          if (s.particles.size() < 2) {
            throw DataFileError(fmt::format("{}: atoms: need at least 2 atoms, got {}", start.path,
                                            s.particles.size()));
          }
          return s;
        }
      },
      config.start);
}

Simulation make_simulation(const RunConfig& config, SystemState state) {
  if (const auto* run = std::get_if<RunStart>(&config.start)) {
    return continued_run(config, *run, std::move(state), parent_final_state(*run).simulation);
  }
  const auto* file = std::get_if<DataFileStart>(&config.start);
  if (file == nullptr) return Simulation(std::move(state.particles), state.box, simulation_params(config));
  try {
    Simulation sim(std::move(state.particles), state.box, simulation_params(config));
    check_initial_forces(sim, file->path);
    return sim;
  } catch (const CellTooSmallError& e) {
    // The file's cell (its lengths, its tilts) or its largest atom is the culprit: name it.
    throw DataFileError(fmt::format("{}: the cell: {}", file->path, e.what()));
  }
}

Simulation make_simulation(const RunConfig& config) {
  // A child reads its parent's final state once, for both its particles and the rest.
  if (const auto* run = std::get_if<RunStart>(&config.start)) {
    const FinalState parent = parent_final_state(*run);
    return continued_run(config, *run, parent_system(*run, parent.simulation), parent.simulation);
  }
  return make_simulation(config, initial_state(config));
}

std::optional<std::string> start_error_field(const std::exception& e) {
  // Only the start's data file or parent run is read: name the config field that points to it.
  if (dynamic_cast<const DataFileError*>(&e) || dynamic_cast<const RunStartError*>(&e)) return "start.path";
  if (dynamic_cast<const PlacementError*>(&e)) return "start.phi";
  if (dynamic_cast<const CellTooSmallError*>(&e)) return "";
  return std::nullopt;
}

std::optional<std::string> start_error_message(const std::exception& e, const std::string& config_name) {
  const auto field = start_error_field(e);
  if (!field) return std::nullopt;
  if (field->empty()) return config_name + ": initial state: " + e.what();
  return config_name + ": field '" + *field + "': " + e.what();
}

fs::path partial_directory(const fs::path& out_dir) {
  fs::path partial = out_dir;
  partial += ".partial";
  return partial;
}

fs::path checkpoint_path(const fs::path& out_dir) { return partial_directory(out_dir) / "checkpoint.bin"; }

bool is_out_of_space(const std::exception& e) {
  int error = 0;
  if (const auto* output = dynamic_cast<const OutputError*>(&e)) error = output->error_number();
  if (const auto* system = dynamic_cast<const std::system_error*>(&e)) error = system->code().value();
  return error == ENOSPC || error == EDQUOT;
}

namespace {

// The checkpoint a requested stop needs. On a full disk the previous one stays in place, and
// the run is stopped for want of space rather than failed.
void write_checkpoint_to_stop(RunRecorder& recorder, const Simulation& sim) {
  try {
    recorder.write_checkpoint(sim);
  } catch (const CheckpointError& e) {
    const int error = write_error_number(recorder.directory());
    if (error == ENOSPC || error == EDQUOT) throw OutputError(e.what(), error);
    throw;
  }
}

// A final state that cannot be written is an output error (a full disk keeps the run's
// checkpoint for a later resume), like any other file of the result.
void write_final_state_or_throw(const fs::path& dir, const RunConfig& config, const Simulation& sim) {
  try {
    write_final_state(dir, to_json(config).dump(), sim);
  } catch (const CheckpointError& e) {
    throw OutputError(e.what(), write_error_number(dir));
  }
}

// The step loop, from wherever the simulation stands to the end, an arrest, a failure or a
// requested stop.
RunResult advance(const RunConfig& config, const RunOptions& options, Simulation& sim,
                  RunRecorder& recorder, std::optional<std::string> failure) {
  RunResult result;
  CheckpointClock clock(config);
  clock.reset(sim.step_count());
  const long first_step = sim.step_count();
  const auto t0 = std::chrono::steady_clock::now();
  while (!failure && sim.step_count() < config.steps && !recorder.stop_early()) {
    const long step = sim.step_count() + 1;
    if (const auto stress = recorder.applied_stress(step)) sim.set_applied_stress(stress->pressure, stress->stress_ratio);
    const bool sample = step % config.sample_every == 0 || step == config.steps || recorder.must_sample(step);
    try {
      sim.step(sample);
    } catch (const CellTooSmallError& e) {
      // The usual cause is a packing blown apart by a shear stress it cannot sustain in
      // steady flow; its density at the failure tells that apart from a cell set up too small.
      failure = fmt::format("at step {}: {}; phi = {:.3g} then", step, e.what(),
                            sim.particles().solid_volume() / sim.box().volume());
      break;
    } catch (const DivergedError& e) {
      failure = fmt::format("at step {}: {}", step, e.what());
      break;
    }
    if (sample) failure = recorder.record(take_sample(sim));
    recorder.maybe_dump(sim);
    if (options.on_step) options.on_step(step);
    // No checkpoint once the run is over: its last sample ends it.
    if (failure || step == config.steps || recorder.stop_early()) continue;
    // A requested stop is honoured at any step; the checkpoint must then be written.
    if (options.stop_requested && options.stop_requested->load()) {
      write_checkpoint_to_stop(recorder, sim);
      result.interrupted = true;
      break;
    }
    if (sample && clock.due(step)) {
      // A periodic checkpoint is a convenience: one that fails (disk full, say) leaves the
      // previous one in place, and the run goes on.
      try {
        recorder.write_checkpoint(sim);
      } catch (const CheckpointError& e) {
        spdlog::warn("at step {}: checkpoint not written, continuing: {}", step, e.what());
      }
      clock.reset(step);
    }
  }
  result.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.steps = sim.step_count();
  result.failure = failure.value_or("");
  result.particle_steps_per_second =
      result.wall_seconds > 0 ? static_cast<double>(result.steps - first_step) * sim.particles().size() / result.wall_seconds
                              : 0;
  return result;
}

}  // namespace

RunResult run_to_directory(const RunConfig& config, const fs::path& out_dir,
                           const RunOptions& options) {
  Simulation sim = make_simulation(config);
  if (options.resume) refuse_existing_output(out_dir, options.overwrite);
  const fs::path partial = options.resume ? partial_directory(out_dir)
                                          : prepare_partial_directory(out_dir, options.overwrite);
  RunRecorder recorder(config, partial, options);
  try {
    std::optional<std::string> failure;
    if (options.resume) {
      recorder.resume(sim);
    } else {
      write_output(partial / "config.json", to_json(config).dump(2) + "\n");
      recorder.open_fresh();
      failure = recorder.record(take_sample(sim));
      recorder.maybe_dump(sim);
    }
    if (options.on_start) options.on_start(sim.step_count());
    RunResult result = advance(config, options, sim, recorder, failure);
    if (result.interrupted) {
      recorder.close();
      return result;
    }
    recorder.finish(result);
    // What a child run starts from; a failed run's state is no start.
    if (result.failure.empty()) write_final_state_or_throw(partial, config, sim);
    write_output(partial / "summary.json", summary_json(config, sim, result, recorder.tc(), recorder.stages_json()).dump(2) + "\n");
    recorder.close();
    publish(partial, out_dir);
    return result;
  } catch (...) {
    // A run that has a checkpoint can still be resumed: keep its work.
    if (!options.resume && !recorder.has_checkpoint()) {
      std::error_code ec;
      fs::remove_all(partial, ec);
    }
    throw;
  }
}

std::optional<std::string> check_first_steps(const RunConfig& config, long max_steps) {
  Simulation sim = make_simulation(config);
  if (auto failure = dynamics_failure(take_sample(sim))) return failure;
  const long steps = std::min(max_steps, config.steps);
  while (sim.step_count() < steps) {
    try {
      sim.step(true);
    } catch (const CellTooSmallError& e) {
      return fmt::format("at step {}: {}", sim.step_count() + 1, e.what());
    } catch (const DivergedError& e) {
      return fmt::format("at step {}: {}", sim.step_count() + 1, e.what());
    }
    if (auto failure = dynamics_failure(take_sample(sim))) {
      return fmt::format("at step {}: {}", sim.step_count(), *failure);
    }
  }
  return std::nullopt;
}

}  // namespace flowarrest
