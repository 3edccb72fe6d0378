#include "campaign/campaign_manager.h"

#include "engine/final_state.h"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <iterator>
#include <fmt/format.h>
#include <set>
#include <spdlog/spdlog.h>
#include <thread>
#include <utility>
#include <unistd.h>

#include "analysis/boundary_models.h"
#include "analysis/bracket.h"
#include "analysis/state_point_groups.h"
#include "campaign/local_executor.h"
#include "campaign/refinement.h"
#include "campaign/run_identity.h"
#include "campaign/run_results.h"
#include "engine/final_state.h"
#include "engine/run_config.h"

namespace flowarrest {

namespace fs = std::filesystem;

namespace {

// User plus system CPU time of this process (RUSAGE_SELF) or of its waited-for children.
double cpu_seconds(int who) {
  rusage usage{};
  ::getrusage(who, &usage);
  auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

int default_workers(const CampaignConfig& config, const CampaignOptions& options) {
  if (options.workers > 0) return options.workers;
  if (config.executor.workers > 0) return config.executor.workers;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

// A run's parent, for a campaign of protocol paths: its hash and its output directory.
struct ParentRun {
  std::string hash;
  std::string dir;
};

db::PlannedRun planned_run(const CampaignConfig& config, const db::RunCoordinates& at,
                           const std::optional<ParentRun>& parent = std::nullopt) {
  auto spec = run_spec(config, at.mu_s, at.stress_ratio, at.pressure, at.n, static_cast<std::uint64_t>(at.seed),
                       parent ? parent->dir : "");
  const std::string hash = run_hash(spec, config.file);  // of the parent's final state, not its path
  // The run reads its spec in its own directory, beside its parent's: named from there, the
  // spec (and the database and its dumps) names no path of this machine, and the work
  // directory can move.
  if (parent) spec["start"]["path"] = (fs::path("..") / parent->hash / "out").string();
  return {hash, spec.dump(), at, parent ? parent->hash : ""};
}

// Where the runs of a protocol-path campaign find their parents (config.parents): the parent
// campaign's done run at the same mu_s, p_a, N and seed, at the parents' stress ratio, with
// the outcome asked for. Read serially: the store is not shared among threads.
class ParentFinder {
 public:
  // The parents' directories, absolute for the checks here; a child's spec names its parent
  // relative to its own run directory (planned_run).
  ParentFinder(const db::Store& store, const CampaignConfig& config, const fs::path& work_dir)
      : store_(store), config_(config), work_dir_(work_dir.empty() ? work_dir : fs::absolute(work_dir)) {
    if (!config.parents) return;
    const auto id = store.find_campaign(config.parents->campaign);
    if (!id) {
      throw ConfigError(config.file, "parents.campaign",
                        fmt::format("no campaign '{}' in the database: launch the parents' campaign first",
                                    config.parents->campaign));
    }
    parent_campaign_ = *id;
  }

  // Nothing for a campaign without parents; for one with them, the parent or, when there is
  // none yet, nothing and a log line saying why.
  std::optional<ParentRun> find(const db::RunCoordinates& at) const {
    if (!config_.parents) return std::nullopt;
    db::RunCoordinates parent_at = at;
    parent_at.stress_ratio = config_.parents->stress_ratio;
    const auto done = store_.done_run_at(parent_campaign_, parent_at);
    const std::string& wanted = config_.parents->outcome;
    std::string why = done ? "ended " + done->outcome + ", not " + wanted : std::string("is not done");
    if (done && (wanted == "any" || done->outcome == wanted)) {
      const fs::path dir = work_dir_ / done->hash / "out";
      if (fs::exists(dir / kFinalStateFileName)) return ParentRun{done->hash, dir.string()};
      // A run done before runs wrote their final states, or one whose directory was not
      // restored with the database, cannot be continued; the rest of the campaign can.
      why = fmt::format("{} has no {}: it was done by an older build, or its run directory is not on this machine",
                        done->hash, kFinalStateFileName);
    }
    spdlog::info("no parent for mu_s = {}, p_a = {}, N = {}, seed {} yet: {}'s run at tau_a/p_a = {} {}", at.mu_s,
                 at.pressure, at.n, at.seed, config_.parents->campaign, parent_at.stress_ratio, why);
    return std::nullopt;
  }
  bool has_parents() const { return config_.parents.has_value(); }

 private:
  const db::Store& store_;
  const CampaignConfig& config_;
  fs::path work_dir_;
  std::int64_t parent_campaign_ = 0;
};

// Resolving each run's config for its hash is most of planning's time at 10^5 runs, so it is
// shared among the cores; the runs keep their order. A run of a protocol path without a parent
// yet is left out.
std::vector<db::PlannedRun> planned_runs(const CampaignConfig& config, std::vector<db::RunCoordinates> grid,
                                         const ParentFinder& parents) {
  std::vector<std::optional<ParentRun>> parent_of;
  if (parents.has_parents()) {
    std::vector<db::RunCoordinates> with_parents;
    for (const auto& at : grid) {
      if (auto parent = parents.find(at)) {
        with_parents.push_back(at);
        parent_of.push_back(std::move(parent));
      }
    }
    grid = std::move(with_parents);
  }
  std::vector<db::PlannedRun> runs(grid.size());
  const std::size_t threads = std::clamp<std::size_t>(std::thread::hardware_concurrency(), 1, 16);
  const std::size_t share = (grid.size() + threads - 1) / threads;
  std::vector<std::exception_ptr> errors(threads);
  std::vector<std::thread> pool;
  for (std::size_t t = 0; t < threads; ++t) {
    pool.emplace_back([&, t] {
      try {
        for (std::size_t i = t * share; i < std::min(grid.size(), (t + 1) * share); ++i) {
          runs[i] = planned_run(config, grid[i], parent_of.empty() ? std::nullopt : parent_of[i]);
        }
      } catch (...) {
        errors[t] = std::current_exception();
      }
    });
  }
  for (std::thread& thread : pool) thread.join();
  for (const std::exception_ptr& error : errors) {
    if (error) std::rethrow_exception(error);
  }
  return runs;
}

db::Boundary boundary_of(const db::RunCoordinates& at) { return {at.mu_s, at.pressure, at.n}; }

campaign::RefinementSettings refinement_settings(const RefinementSpec& spec) {
  campaign::RefinementSettings settings;
  settings.design = campaign::parse_refinement_design(spec.design).value_or(campaign::RefinementDesign::kBisection);
  settings.tolerance = spec.tolerance;
  settings.seeds = spec.seeds;
  settings.max_points = spec.max_points;
  return settings;
}

std::vector<db::BoundaryRunRecord> runs_of(const std::vector<db::BoundaryRunRecord>& runs, const db::Boundary& boundary) {
  std::vector<db::BoundaryRunRecord> of;
  for (const db::BoundaryRunRecord& run : runs) {
    if (boundary_of(run.at) == boundary) of.push_back(run);
  }
  return of;
}

// The runs planned at a stress ratio of the boundary (seeds are numbered 1 on).
int runs_at(const std::vector<db::StatePoint>& group, double stress_ratio) {
  for (const db::StatePoint& p : group) {
    if (p.at.stress_ratio == stress_ratio) return p.runs;
  }
  return 0;
}

// A live bar on a terminal; a log line per finished run otherwise.
class CampaignProgress {
 public:
  explicit CampaignProgress(bool enabled)
      : enabled_(enabled), terminal_(isatty(STDERR_FILENO) != 0), start_(std::chrono::steady_clock::now()) {}
  ~CampaignProgress() {
    if (line_open_) std::fprintf(stderr, "\n");
  }
  void update(const db::StatusCounts& c, long finished_here) {
    if (!enabled_) return;
    const long total = c.queued + c.running + c.done + c.failed + c.lost;
    const long remaining = c.queued + c.running;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const std::string eta = finished_here > 0 ? fmt::format("{:.0f} s", elapsed * remaining / finished_here) : "?";
    const int width = 30;
    const int filled = total > 0 ? static_cast<int>(width * (c.done + c.failed) / total) : 0;
    const std::string line = fmt::format("[{}{}] {}/{} runs done, {} running, {} failed, ETA {}",
                                         std::string(filled, '#'), std::string(width - filled, '.'),
                                         c.done, total, c.running, c.failed, eta);
    if (terminal_) {
      std::fprintf(stderr, "\r\033[K%s", line.c_str());
      std::fflush(stderr);
      line_open_ = true;
    } else if (c.done + c.failed != last_finished_) {  // a log line per finished run
      spdlog::info("{}", line);
    }
    last_finished_ = c.done + c.failed;
  }

 private:
  bool enabled_, terminal_, line_open_ = false;
  std::chrono::steady_clock::time_point start_;
  long last_finished_ = -1;
};

class Manager {
 public:
  Manager(db::Store& store, std::int64_t campaign_id, const CampaignConfig& config, Executor& executor,
          const CampaignOptions& options)
      : store_(store), id_(campaign_id), config_(config), options_(options), executor_(executor),
        progress_(options.show_progress) {}

  // Runs left running by an earlier manager that the executor cannot report on go back to
  // the queue, with their attempt back: the manager's death is not theirs to count, and its
  // workers checkpoint when it dies.
  void requeue_lost() {
    int lost = 0;
    for (const db::RunRecord& run : store_.runs(id_, db::RunStatus::kRunning)) {
      if (executor_.adopts(run.id, run.worker_host, run.worker_pid)) continue;
      store_.requeue(run.id, db::Store::kRequeuedAfterManagerStopped, db::Store::Attempt::kRefunded);
      ++lost;
    }
    if (lost > 0) spdlog::info("requeued {} runs left running by an earlier manager", lost);
  }

  // One round: record what has finished (waiting up to wait_seconds), refine once the queue
  // is empty and a run has ended since the last refinement, and start what is queued. Returns
  // whether the campaign is complete.
  //
  // Each boundary is refined as soon as its own runs are done, not once every run of the
  // campaign is: a worker that would wait for another boundary's last run starts this one's
  // next point instead. Each boundary's points follow from its own results alone, so the
  // campaign's runs are the same either way.
  bool step(double wait_seconds) {
    for (const auto& c : executor_.wait(wait_seconds)) record(c);
    executor_.recorded();
    // Points whose runs are all done already (another campaign's) leave the queue empty:
    // refine again, for the next point.
    while (refine_due() && !any_queued()) refine();
    if (executor_.running() == 0 && !any_queued()) return true;
    if (stopping()) return false;  // start nothing new
    start_queued();
    progress_.update(store_.counts(id_), finished_here_);
    return false;
  }

  CampaignOutcome run(double poll_seconds) {
    CampaignOutcome outcome;
    requeue_lost();
    for (;;) {
      if (stopping()) {
        for (const auto& c : executor_.stop()) record(c);
        executor_.recorded();
        outcome.interrupted = true;
        outcome.stopped_by = out_of_space_;
        break;
      }
      if (step(poll_seconds)) break;
    }
    const db::StatusCounts c = store_.counts(id_);
    outcome.runs_done = c.done;
    outcome.runs_failed = c.failed;
    return outcome;
  }

 private:
  bool any_queued() const { return !store_.next_runs(id_, db::RunStatus::kQueued, 0, 1).empty(); }

  // On request, or because the disk is full: every run started now would fail for want of space.
  bool stopping() const {
    return !out_of_space_.empty() || (options_.stop_requested && options_.stop_requested->load());
  }

  // The queue is read a page at a time, as far as the free slots go: a campaign of 10^5 runs
  // costs no more per round than a small one.
  void start_queued() {
    const std::size_t free = executor_.free_slots();
    std::vector<RunTask> tasks;
    std::int64_t after = 0;
    while (tasks.size() < free) {
      const auto page = store_.next_runs(id_, db::RunStatus::kQueued, after, free - tasks.size());
      if (page.empty()) break;
      for (const db::RunRecord& run : page) {
        if (executor_.has_result(run.hash)) {  // finished before the last manager could record it
          store_.mark_running(run.id, "", 0);
          ingest(run.id, run.hash, run.at);
          continue;
        }
        tasks.push_back({run.id, run.hash, run.spec_json});
      }
      after = page.back().id;
    }
    if (tasks.empty()) return;
    for (const StartedRun& s : executor_.start(tasks)) store_.mark_running(s.run_id, s.host, s.pid);
  }

  void ingest(std::int64_t run_id, const std::string& hash, const db::RunCoordinates& at) {
    const fs::path out = executor_.run_dir(hash) / "out";
    try {
      const db::ResultRecord result = read_run_result(out);
      store_.mark_done(run_id, result, read_downsampled_timeseries(out, read_collision_time(out)));
      ++finished_here_;
      ended_since_refined_.insert(boundary_of(at));
    } catch (const std::exception& e) {
      crashed(run_id, hash, fmt::format("unreadable result: {}", e.what()));
    }
  }

  void crashed(std::int64_t run_id, const std::string& hash, const std::string& reason) {
    const auto run = store_.run_by_hash(hash);
    if (run && run->attempts < config_.executor.max_attempts) {
      spdlog::warn("run {} ({}): {}; retrying", run_id, hash, reason);
      store_.requeue(run_id, reason);
    } else {
      spdlog::error("run {} ({}): {}; giving up after {} attempts", run_id, hash, reason,
                    run ? run->attempts : 0);
      store_.mark_failed(run_id, reason);
      ++finished_here_;
      if (run) {
        ended_since_refined_.insert(boundary_of(run->at));
      } else {
        refine_everything_ = true;
      }
    }
  }

  void record(const RunCompletion& c) {
    // A later manager may hear again of a run an earlier one recorded.
    const auto run = store_.run_by_hash(c.hash);
    if (!run || run->status == db::RunStatus::kDone || run->status == db::RunStatus::kFailed) return;
    switch (c.kind) {
      case RunCompletion::Kind::kFinished:
      case RunCompletion::Kind::kRunFailed:
        return ingest(c.run_id, c.hash, run->at);
      case RunCompletion::Kind::kInterrupted:
        return store_.requeue(c.run_id, c.reason.empty() ? "interrupted: checkpoint written, resumes from it" : c.reason,
                              db::Store::Attempt::kRefunded);
      case RunCompletion::Kind::kCrashed:
        return crashed(c.run_id, c.hash, c.reason);
      case RunCompletion::Kind::kNoSpace:
        if (out_of_space_.empty()) {
          out_of_space_ = fmt::format("{}: no space left on device: run {} could not write its files",
                                      executor_.run_dir(c.hash).string(), c.run_id);
        }
        return store_.requeue(c.run_id, "stopped: no space left on device; resumes from its last checkpoint",
                              db::Store::Attempt::kRefunded);
    }
  }

  bool refine_due() const { return refine_everything_ || !ended_since_refined_.empty(); }

  // The boundaries whose state points may have changed since the last refine(): every one at
  // first (an earlier manager may have left results unrefined), then those where a run has
  // ended or a point was added. Any other boundary's points are as they were when it last
  // proposed nothing, so it would propose nothing again; leaving it out spares reading all
  // the campaign's runs after every completion.
  std::vector<std::vector<db::StatePoint>> boundaries_to_refine() {
    if (refine_everything_) {
      refine_everything_ = false;
      ended_since_refined_.clear();
      return analysis::group_by_boundary(store_.state_points(id_));
    }
    std::vector<std::vector<db::StatePoint>> groups;
    for (const db::Boundary& boundary : std::exchange(ended_since_refined_, {})) {
      groups.push_back(store_.state_points(id_, boundary));
    }
    return groups;
  }

  // A new state point on each boundary where the design finds one. A boundary that gets one is
  // refined again next time, even when every run of the new point is already done (shared with
  // another campaign in the database): refinement must then go on to the next point, not end
  // the campaign.
  void refine() {
    const campaign::RefinementSettings settings = refinement_settings(config_.refinement);
    const auto groups = boundaries_to_refine();
    if (groups.empty()) return;
    const std::vector<db::RefinementPoint> recorded = store_.refinement_points(id_);
    // The likelihood design fits the runs themselves; bisection reads the state points only.
    const std::vector<db::BoundaryRunRecord> done =
        settings.design == campaign::RefinementDesign::kLikelihood ? store_.done_runs(id_)
                                                                   : std::vector<db::BoundaryRunRecord>{};
    std::vector<db::PlannedRun> runs;
    std::vector<db::RefinementPoint> chosen;
    const ParentFinder parents(store_, config_, executor_.work_dir());
    for (const auto& group : groups) {
      if (group.empty()) continue;
      const db::Boundary boundary = boundary_of(group.front().at);
      const int added = points_added(group, recorded, boundary);
      const auto choice = campaign::choose_state_point(group, runs_of(done, boundary), settings, added);
      if (!choice) continue;
      db::RunCoordinates at = group.front().at;
      at.stress_ratio = choice->stress_ratio;
      // A design may add seeds where runs are already: it numbers them on.
      const int first_seed = runs_at(group, choice->stress_ratio) + 1;
      spdlog::info("refining mu_s = {}, p_a = {}, N = {} by {}: tau_a/p_a = {}, seeds {}..{} ({})", at.mu_s,
                   at.pressure, at.n, campaign::to_string(settings.design), at.stress_ratio, first_seed,
                   first_seed + settings.seeds - 1, choice->reason);
      const std::size_t planned_before = runs.size();
      for (int seed = first_seed; seed < first_seed + settings.seeds; ++seed) {
        at.seed = seed;
        const auto parent = parents.find(at);
        if (parents.has_parents() && !parent) continue;  // a seed the parents' campaign has no parent for
        runs.push_back(planned_run(config_, at, parent));
      }
      // A campaign of paths has no more seeds than its parents: a point whose every seed lacks a
      // parent adds nothing, and refining the boundary again would choose it again, forever.
      if (runs.size() == planned_before) {
        spdlog::warn("mu_s = {}, p_a = {}, N = {}: the design's next point (tau_a/p_a = {}, seeds {}..{}) has no "
                     "parent run; this boundary is refined no further until another of its runs ends",
                     at.mu_s, at.pressure, at.n, at.stress_ratio, first_seed, first_seed + settings.seeds - 1);
        continue;
      }
      at.seed = first_seed;
      chosen.push_back({at, settings.seeds, added, campaign::to_string(settings.design), choice->reason});
      ended_since_refined_.insert(boundary);
    }
    store_.add_refined_runs(id_, runs, chosen);
  }

  // The groups of seeds refinement added to a boundary: those it recorded, or for a campaign
  // refined before they were recorded, its state points off the initial grid.
  int points_added(const std::vector<db::StatePoint>& group, const std::vector<db::RefinementPoint>& recorded,
                   const db::Boundary& boundary) const {
    const auto& grid = config_.sweep.stress_ratio;
    const auto off_grid = std::count_if(group.begin(), group.end(), [&](const db::StatePoint& p) {
      return std::find(grid.begin(), grid.end(), p.at.stress_ratio) == grid.end();
    });
    const auto logged = std::count_if(recorded.begin(), recorded.end(),
                                      [&](const db::RefinementPoint& p) { return boundary_of(p.at) == boundary; });
    return static_cast<int>(std::max(off_grid, logged));
  }

  db::Store& store_;
  std::int64_t id_;
  const CampaignConfig& config_;
  const CampaignOptions& options_;
  Executor& executor_;
  CampaignProgress progress_;
  long finished_here_ = 0;
  bool refine_everything_ = true;  // until the first refine()
  std::set<db::Boundary> ended_since_refined_;  // or gained a point
  std::string out_of_space_;  // why the campaign stops: a run found the disk full
};

}  // namespace

fs::path campaign_work_dir(const std::string& db_path) { return fs::path(db_path + ".runs"); }

std::int64_t plan_campaign(db::Store& store, const CampaignConfig& config, const fs::path& work_dir) {
  if (config.parents && work_dir.empty()) {
    throw std::invalid_argument("plan_campaign: a campaign of protocol paths needs the runs' work directory");
  }
  const ParentFinder parents(store, config, work_dir);
  const std::int64_t id = store.create_or_get_campaign(config.name, to_json(config).dump());
  std::vector<db::RunCoordinates> grid;
  for (double mu : config.sweep.mu_s)
    for (double p : config.sweep.pressure)
      for (long n : config.sweep.n)
        for (double r : config.sweep.stress_ratio)
          for (int seed = 1; seed <= config.sweep.seeds; ++seed) grid.push_back({mu, r, p, n, seed});
  store.add_runs(id, planned_runs(config, std::move(grid), parents));  // one transaction, not one a run
  return id;
}

CampaignOutcome run_campaign(db::Store& store, std::int64_t campaign_id, const CampaignConfig& config,
                             const fs::path& work_dir, const CampaignOptions& options) {
  fs::create_directories(work_dir);
  const auto start = std::chrono::steady_clock::now();
  const double self_before = cpu_seconds(RUSAGE_SELF), children_before = cpu_seconds(RUSAGE_CHILDREN);
  LocalExecutor executor(work_dir, options.program, default_workers(config, options));
  CampaignOutcome outcome = Manager(store, campaign_id, config, executor, options).run(0.25);
  if (outcome.stopped_by.empty()) update_critical_values(store, campaign_id);  // a full disk would refuse it
  outcome.workers = default_workers(config, options);
  outcome.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  outcome.worker_cpu_seconds = cpu_seconds(RUSAGE_CHILDREN) - children_before;
  outcome.manager_cpu_seconds = cpu_seconds(RUSAGE_SELF) - self_before;
  return outcome;
}

CampaignOutcome run_campaign_with(Executor& executor, db::Store& store, std::int64_t campaign_id,
                                  const CampaignConfig& config, const CampaignOptions& options, double poll_seconds) {
  CampaignOutcome outcome = Manager(store, campaign_id, config, executor, options).run(poll_seconds);
  if (!outcome.interrupted) update_critical_values(store, campaign_id);
  return outcome;
}

bool sync_campaign(Executor& executor, db::Store& store, std::int64_t campaign_id, const CampaignConfig& config,
                   const CampaignOptions& options) {
  Manager manager(store, campaign_id, config, executor, options);
  manager.requeue_lost();
  const bool complete = manager.step(0);
  update_critical_values(store, campaign_id);
  return complete;
}

// The bracket's records (the paper's definition) and, beside them, the models' over the
// individual runs (docs/critical-values.md): all of them replaced at once.
void update_critical_values(db::Store& store, std::int64_t campaign_id) {
  std::vector<db::CriticalValueRecord> records = analysis::estimate_critical_values(store.state_points(campaign_id));
  std::vector<db::CriticalValueRecord> models = analysis::estimate_with_models(store.done_runs(campaign_id));
  records.insert(records.end(), std::make_move_iterator(models.begin()), std::make_move_iterator(models.end()));
  store.replace_critical_values(campaign_id, records);
}

}  // namespace flowarrest
