#include "engine/run.h"

#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <fmt/os.h>
#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/lammps_data.h"
#include "engine/lammps_dump.h"
#include "engine/random_start.h"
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
    "sxx,syy,szz,sxy,sxz,syz,p,tau,mu,ac,lx,ly,lz,xy,xz,yz,flips,neighbor_builds\n";

void write_sample_row(std::ofstream& out, const Sample& s) {
  const Mat3& t = s.stress;
  out << fmt::format(
      "{},{:.17g},{:.17g},{:.17g},{:.17g},{},{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},"
      "{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},"
      "{:.17g},{:.17g},{},{}\n",
      s.step, s.time, s.kinetic_translational, s.kinetic_rotational, s.potential, s.contacts,
      s.sliding, s.coordination, s.phi, s.volume, t(0, 0), t(1, 1), t(2, 2), t(0, 1), t(0, 2),
      t(1, 2), s.pressure, s.shear_stress, s.stress_ratio, s.fabric_anisotropy, s.lx, s.ly, s.lz,
      s.xy, s.xz, s.yz, s.flips, s.neighbor_builds);
}

json sample_json(const Sample& s) {
  const Mat3& t = s.stress;
  return {{"step", s.step},
          {"time", s.time},
          {"phi", s.phi},
          {"volume", s.volume},
          {"pressure", s.pressure},
          {"shear_stress", s.shear_stress},
          {"stress_ratio", s.stress_ratio},
          {"stress", {{"xx", t(0, 0)}, {"yy", t(1, 1)}, {"zz", t(2, 2)},
                      {"xy", t(0, 1)}, {"xz", t(0, 2)}, {"yz", t(1, 2)}}},
          {"contacts", s.contacts},
          {"sliding_contacts", s.sliding},
          {"Z", s.coordination},
          {"fabric_anisotropy", s.fabric_anisotropy},
          {"kinetic_energy_translational", s.kinetic_translational},
          {"kinetic_energy_rotational", s.kinetic_rotational},
          {"potential_energy", s.potential},
          {"cell", {{"lx", s.lx}, {"ly", s.ly}, {"lz", s.lz},
                    {"xy", s.xy}, {"xz", s.xz}, {"yz", s.yz}}},
          {"flips", s.flips},
          {"neighbor_builds", s.neighbor_builds}};
}

void check_finite(const Sample& s) {
  const double probe = s.kinetic_translational + s.kinetic_rotational + s.pressure + s.xy;
  if (!std::isfinite(probe)) {
    throw RunFailure(fmt::format("the dynamics diverged (non-finite energy or stress) at step {}",
                                 s.step));
  }
}

std::ofstream open_output(const fs::path& path) {
  std::ofstream out(path);
  if (!out) throw OutputError(fmt::format("{}: cannot open for writing", path.string()));
  return out;
}

fs::path prepare_partial_directory(const fs::path& out_dir, bool overwrite) {
  if (fs::exists(out_dir) && !overwrite) {
    throw OutputError(fmt::format(
        "{}: output directory already exists (choose another --out, or --force to replace it)",
        out_dir.string()));
  }
  fs::path partial = out_dir;
  partial += ".partial";
  std::error_code ec;
  fs::remove_all(partial, ec);
  if (!fs::create_directories(partial, ec) || ec) {
    throw OutputError(fmt::format("{}: cannot create directory: {}", partial.string(),
                                  ec ? ec.message() : "unknown error"));
  }
  return partial;
}

void publish(const fs::path& partial, const fs::path& out_dir) {
  std::error_code ec;
  fs::remove_all(out_dir, ec);
  fs::rename(partial, out_dir, ec);
  if (ec) throw OutputError(fmt::format("{}: cannot rename into place: {}", out_dir.string(), ec.message()));
}

}  // namespace

Simulation make_simulation(const RunConfig& config) {
  return std::visit(
      [&](const auto& start) {
        using T = std::decay_t<decltype(start)>;
        if constexpr (std::is_same_v<T, RandomStartSpec>) {
          RandomStart s = make_random_start(start);
          return Simulation(std::move(s.particles), s.box, simulation_params(config));
        } else {
          SystemState s = read_lammps_data(start.path);
          if (s.particles.size() < 2) {
            throw DataFileError(fmt::format("{}: atoms: need at least 2 atoms, got {}", start.path,
                                            s.particles.size()));
          }
          return Simulation(std::move(s.particles), s.box, simulation_params(config));
        }
      },
      config.start);
}

RunResult run_to_directory(const RunConfig& config, const fs::path& out_dir,
                           const RunOptions& options) {
  Simulation sim = make_simulation(config);
  const fs::path partial = prepare_partial_directory(out_dir, options.overwrite);
  try {
    open_output(partial / "config.json") << to_json(config).dump(2) << "\n";
    std::ofstream series = open_output(partial / "timeseries.csv");
    series << kTimeseriesHeader;
    std::ofstream dump;
    if (config.dump_every > 0) dump = open_output(partial / "dump.lammpstrj");

    Sample last;
    auto record = [&](const Sample& s) {
      check_finite(s);
      last = s;
      write_sample_row(series, s);
      if (options.on_sample) options.on_sample(s, config.steps);
    };
    const auto t0 = std::chrono::steady_clock::now();
    record(take_sample(sim));
    if (dump.is_open()) write_lammps_dump(dump, 0, sim.particles(), sim.box());
    for (long step = 1; step <= config.steps; ++step) {
      const bool sample = step % config.sample_every == 0 || step == config.steps;
      try {
        sim.step(sample);
      } catch (const CellTooSmallError& e) {
        throw RunFailure(fmt::format("at step {}: {}", step, e.what()));
      }
      if (sample) record(take_sample(sim));
      if (dump.is_open() && step % config.dump_every == 0) {
        write_lammps_dump(dump, step, sim.particles(), sim.box());
      }
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    RunResult result{last, wall, 0};
    result.particle_steps_per_second =
        wall > 0 ? static_cast<double>(config.steps) * sim.particles().size() / wall : 0;

    json summary = {{"engine_version", kEngineVersion},
                    {"status", "completed"},
                    {"protocol", protocol_name(config.protocol)},
                    {"N", sim.particles().size()},
                    {"steps", config.steps},
                    {"dt", sim.params().dt},
                    {"final", sample_json(result.final)},
                    {"wall_seconds", wall},
                    {"particle_steps_per_second", result.particle_steps_per_second}};
    open_output(partial / "summary.json") << summary.dump(2) << "\n";
    series.close();
    dump.close();
    if (!series || (config.dump_every > 0 && !dump)) {
      throw OutputError(fmt::format("{}: write failed", partial.string()));
    }
    publish(partial, out_dir);
    return result;
  } catch (...) {
    std::error_code ec;
    fs::remove_all(partial, ec);
    throw;
  }
}

}  // namespace flowarrest
