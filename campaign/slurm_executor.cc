#include "campaign/slurm_executor.h"

#include <algorithm>
#include <chrono>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <spdlog/spdlog.h>
#include <sstream>
#include <thread>

#include "campaign/text_file.h"
#include "campaign/internal/subprocess.h"
#include "campaign/worker_record.h"

namespace flowarrest {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// A word for a bash script, single-quoted.
std::string shell_quoted(const std::string& word) {
  std::string out = "'";
  for (char c : word) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string task_id(std::int64_t job, std::size_t task) { return fmt::format("{}_{}", job, task); }

// squeue's ids of array tasks: "12_3", or "12_[4-9%2]" for tasks not yet started one by one.
void add_task_ids(const std::string& id, std::set<std::string>& out) {
  const auto open = id.find("_[");
  if (open == std::string::npos) {
    out.insert(id);
    return;
  }
  const std::string job = id.substr(0, open);
  std::string ranges = id.substr(open + 2);
  ranges = ranges.substr(0, ranges.find_first_of("%]"));
  std::stringstream s(ranges);
  for (std::string range; std::getline(s, range, ',');) {
    const auto dash = range.find('-');
    const long first = std::stol(range.substr(0, dash));
    const long last = dash == std::string::npos ? first : std::stol(range.substr(dash + 1));
    for (long k = first; k <= last; ++k) out.insert(fmt::format("{}_{}", job, k));
  }
}

// One field of `scontrol -o show job` (KEY=VALUE words), or "".
std::string scontrol_field(const std::string& text, const std::string& key) {
  std::stringstream s(text);
  for (std::string word; s >> word;) {
    if (word.rfind(key + "=", 0) == 0) return word.substr(key.size() + 1);
  }
  return "";
}

std::string last_line(const fs::path& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  }
  return last;
}

}  // namespace

// --- settings ---------------------------------------------------------------------------------

namespace {
fs::path settings_path(const fs::path& work_dir) { return work_dir / "slurm" / "settings.json"; }
}  // namespace

bool has_slurm_settings(const fs::path& work_dir) { return fs::exists(settings_path(work_dir)); }

void save_slurm_settings(const fs::path& work_dir, const SlurmSettings& s) {
  fs::create_directories(work_dir / "slurm");
  const json j{{"partition", s.partition},       {"time_limit", s.time_limit},
               {"array_max", s.array_max},       {"runs_per_task", s.runs_per_task},
               {"sbatch_args", s.sbatch_args},   {"signal_seconds", s.signal_seconds},
               {"program", s.program},           {"job_name", s.job_name}};
  write_atomically(settings_path(work_dir).string(), j.dump(2) + "\n");
}

bool sbatch_on_path() { return campaign::internal::run_program({"sbatch", "--version"}).exit_status != 127; }

SlurmSettings load_slurm_settings(const fs::path& work_dir) {
  const fs::path path = settings_path(work_dir);
  try {
    const json j = json::parse(read_text(path).value_or(""));
    SlurmSettings s;
    s.partition = j.at("partition").get<std::string>();
    s.time_limit = j.at("time_limit").get<std::string>();
    s.array_max = j.at("array_max").get<int>();
    s.runs_per_task = j.at("runs_per_task").get<int>();
    s.sbatch_args = j.at("sbatch_args").get<std::vector<std::string>>();
    s.signal_seconds = j.at("signal_seconds").get<int>();
    s.program = j.at("program").get<std::string>();
    s.job_name = j.at("job_name").get<std::string>();
    return s;
  } catch (const json::exception& e) {
    throw SlurmError(fmt::format("{}: not a flowarrest Slurm settings file: {}", path.string(), e.what()));
  }
}

// --- executor ---------------------------------------------------------------------------------

SlurmExecutor::SlurmExecutor(fs::path work_dir, SlurmSettings settings)
    : Executor(std::move(work_dir)), settings_(std::move(settings)) {
  settings_.runs_per_task = std::max(1, settings_.runs_per_task);
  for (const char* sub : {"arrays", "jobs", "logs"}) fs::create_directories(slurm_dir() / sub);
  for (const auto& entry : fs::directory_iterator(slurm_dir() / "jobs")) {
    if (entry.path().extension() != ".json") continue;
    try {
      const json j = json::parse(read_text(entry.path()).value_or(""));
      Job job;
      job.id = j.at("job_id").get<std::int64_t>();
      job.tasks = j.at("tasks").get<std::vector<std::vector<std::string>>>();
      job.run_ids = j.at("run_ids").get<std::vector<std::vector<std::int64_t>>>();
      jobs_[job.id] = std::move(job);
    } catch (const json::exception& e) {
      throw SlurmError(fmt::format("{}: not a flowarrest job record: {}", entry.path().string(), e.what()));
    }
  }
}

int SlurmExecutor::max_array_size() const {
  if (max_array_size_ > 0) return max_array_size_;
  max_array_size_ = 1001;  // Slurm's default
  const campaign::internal::ProgramResult r = campaign::internal::run_program({"scontrol", "show", "config"});
  std::stringstream s(r.out);
  for (std::string line; std::getline(s, line);) {
    if (line.rfind("MaxArraySize", 0) != 0) continue;
    const auto eq = line.find('=');
    if (eq != std::string::npos) max_array_size_ = std::max(1, std::atoi(line.c_str() + eq + 1));
  }
  return max_array_size_;
}

std::vector<StartedRun> SlurmExecutor::start(const std::vector<RunTask>& queued) {
  std::vector<std::vector<const RunTask*>> tasks;
  for (const RunTask& run : queued) {
    fs::create_directories(run_dir(run.hash));
    std::ofstream(run_dir(run.hash) / "spec.json") << run.spec_json << "\n";
    if (tasks.empty() || static_cast<int>(tasks.back().size()) == settings_.runs_per_task) tasks.emplace_back();
    tasks.back().push_back(&run);
  }
  std::vector<StartedRun> started;
  const std::size_t per_array = static_cast<std::size_t>(max_array_size());
  std::size_t arrays = 0;
  for (const auto& entry : fs::directory_iterator(slurm_dir() / "arrays")) arrays += entry.path().extension() == ".tasks";
  for (std::size_t first = 0; first < tasks.size(); first += per_array) {
    const std::vector<std::vector<const RunTask*>> chunk(
        tasks.begin() + static_cast<long>(first), tasks.begin() + static_cast<long>(std::min(tasks.size(), first + per_array)));
    const std::int64_t job = submit_array(fmt::format("{:04d}", arrays++), chunk);
    for (const auto& task : chunk)
      for (const RunTask* run : task) started.push_back({run->run_id, "slurm", job});
  }
  return started;
}

std::int64_t SlurmExecutor::submit_array(const std::string& name, const std::vector<std::vector<const RunTask*>>& tasks) {
  const fs::path list = slurm_dir() / "arrays" / (name + ".tasks");
  const fs::path script = slurm_dir() / "arrays" / (name + ".sbatch");
  std::string lines;
  for (const auto& task : tasks) {
    for (std::size_t k = 0; k < task.size(); ++k) lines += (k ? " " : "") + task[k]->hash;
    lines += "\n";
  }
  write_atomically(list.string(), lines);
  // What sbatch could misparse in a directive (a path with spaces) goes on its command line.
  // --requeue, explicitly, whatever the cluster's JobRequeue: a task whose node is lost is
  // rerun by Slurm elsewhere, where its runs continue from their checkpoints and its done
  // runs are skipped; a stale copy on a node that wakes up finds each run's lock held and
  // stands down. The manager retries what Slurm does not.
  write_atomically(
      script.string(),
      fmt::format("#!/bin/bash\n"
                  "# flowarrest array: task i runs the runs on line i + 1 of {0}\n"
                  "#SBATCH --open-mode=append\n"
                  "#SBATCH --requeue\n"
                  "#SBATCH --signal=B:TERM@{1}\n"
                  "exec {2} worker --work-dir {3} --tasks {4} --index \"$SLURM_ARRAY_TASK_ID\"\n",
                  list.string(), settings_.signal_seconds, shell_quoted(settings_.program),
                  shell_quoted(work_dir().string()), shell_quoted(list.string())));
  std::vector<std::string> argv{"sbatch", "--parsable", "--job-name=" + settings_.job_name,
                                "--output=" + (slurm_dir() / "logs" / "%A_%a.out").string()};
  std::string array = fmt::format("--array=0-{}", tasks.size() - 1);
  if (settings_.array_max > 0) array += fmt::format("%{}", settings_.array_max);
  argv.push_back(array);
  if (!settings_.partition.empty()) argv.push_back("--partition=" + settings_.partition);
  if (!settings_.time_limit.empty()) argv.push_back("--time=" + settings_.time_limit);
  argv.insert(argv.end(), settings_.sbatch_args.begin(), settings_.sbatch_args.end());
  argv.push_back(script.string());
  const campaign::internal::ProgramResult r = campaign::internal::run_program(argv);
  if (!r.ok()) {
    std::string message = r.err.empty() ? r.out : r.err;
    std::replace(message.begin(), message.end(), '\n', ' ');
    throw SlurmError(fmt::format("sbatch failed (exit {}): {}", r.exit_status, message));
  }
  Job job;
  try {
    job.id = std::stoll(r.out.substr(0, r.out.find_first_of(";\n")));
  } catch (const std::exception&) {
    throw SlurmError(fmt::format("sbatch printed no job id: '{}'", r.out));
  }
  for (const auto& task : tasks) {
    job.tasks.emplace_back();
    job.run_ids.emplace_back();
    for (const RunTask* run : task) {
      job.tasks.back().push_back(run->hash);
      job.run_ids.back().push_back(run->run_id);
    }
  }
  save_job(job);
  std::size_t runs = 0;
  for (const auto& task : tasks) runs += task.size();
  spdlog::info("submitted Slurm array job {}: {} tasks, {} runs", job.id, tasks.size(), runs);
  const std::int64_t id = job.id;
  jobs_[id] = std::move(job);
  return id;
}

void SlurmExecutor::save_job(const Job& job) const {
  const json j{{"job_id", job.id}, {"tasks", job.tasks}, {"run_ids", job.run_ids}};
  write_atomically((slurm_dir() / "jobs" / fmt::format("{}.json", job.id)).string(), j.dump() + "\n");
}

std::vector<std::int64_t> SlurmExecutor::job_ids() const {
  std::vector<std::int64_t> ids;
  for (const auto& [id, job] : jobs_) ids.push_back(id);
  return ids;
}

namespace {

std::string joined_ids(const std::vector<std::int64_t>& ids) {
  return fmt::format("{}", fmt::join(ids, ","));
}

// squeue's lines for the jobs (one per array task), or nothing when squeue cannot tell.
std::optional<std::vector<std::string>> squeue_lines(const std::vector<std::int64_t>& ids, const char* format) {
  if (ids.empty()) return std::vector<std::string>{};
  const campaign::internal::ProgramResult r = campaign::internal::run_program({"squeue", "-h", "-r", "-j", joined_ids(ids), "-o", format});
  if (!r.ok()) {
    // Jobs that have all left the queue (and slurmctld's memory) are "invalid" to squeue.
    if (r.err.find("Invalid job id") != std::string::npos) return std::vector<std::string>{};
    spdlog::warn("squeue failed (exit {}): {}; polling again later", r.exit_status, r.err);
    return std::nullopt;
  }
  std::vector<std::string> lines;
  std::stringstream s(r.out);
  for (std::string line; std::getline(s, line);) {
    if (!line.empty()) lines.push_back(line);
  }
  return lines;
}

}  // namespace

SlurmQueueCounts SlurmExecutor::queue_counts() const {
  SlurmQueueCounts counts;
  const auto lines = squeue_lines(job_ids(), "%t");
  if (!lines) throw SlurmError("squeue failed: cannot count the campaign's Slurm tasks");
  for (const auto& state : *lines) {
    if (state == "PD") {
      ++counts.pending;
    } else if (state == "R" || state == "CG") {
      ++counts.running;
    } else {
      ++counts.other;
    }
  }
  return counts;
}

int SlurmExecutor::running() const {
  int runs = 0;
  for (const auto& [id, job] : jobs_)
    for (std::size_t t = 0; t < job.tasks.size(); ++t) {
      if (!job.collected.count(t)) runs += static_cast<int>(job.tasks[t].size());
    }
  return runs;
}

bool SlurmExecutor::adopts(std::int64_t run_id, const std::string& host, std::int64_t pid) const {
  if (host != "slurm") return false;
  const auto it = jobs_.find(pid);
  if (it == jobs_.end()) return false;
  for (const auto& ids : it->second.run_ids) {
    if (std::find(ids.begin(), ids.end(), run_id) != ids.end()) return true;
  }
  return false;
}

std::vector<RunCompletion> SlurmExecutor::wait(double timeout_seconds) {
  if (jobs_.empty()) return {};
  if (timeout_seconds > 0) std::this_thread::sleep_for(std::chrono::duration<double>(timeout_seconds));
  const auto lines = squeue_lines(job_ids(), "%i");
  if (!lines) return {};
  std::set<std::string> queued;
  for (const auto& line : *lines) add_task_ids(line, queued);
  std::vector<RunCompletion> done;
  for (auto& [id, job] : jobs_) {
    for (std::size_t t = 0; t < job.tasks.size(); ++t) {
      if (job.collected.count(t) || queued.count(task_id(id, t))) continue;
      for (auto& c : collect(job, t)) done.push_back(std::move(c));
      job.collected.insert(t);
    }
  }
  return done;
}

void SlurmExecutor::recorded() {
  for (auto it = jobs_.begin(); it != jobs_.end();) {
    if (it->second.collected.size() == it->second.tasks.size()) {
      std::error_code ignored;
      fs::remove(slurm_dir() / "jobs" / fmt::format("{}.json", it->first), ignored);
      it = jobs_.erase(it);
    } else {
      ++it;
    }
  }
}

std::vector<RunCompletion> SlurmExecutor::collect(const Job& job, std::size_t task) const {
  std::vector<RunCompletion> done;
  for (std::size_t k = 0; k < job.tasks[task].size(); ++k) {
    done.push_back(settle(job, task, job.run_ids[task][k], job.tasks[task][k]));
  }
  return done;
}

// How a run of a task that has left the queue ended: its result, else what the worker wrote,
// else what Slurm says of the task (a task killed outright leaves no worker record).
RunCompletion SlurmExecutor::settle(const Job& job, std::size_t task, std::int64_t run_id, const std::string& hash) const {
  RunCompletion c{run_id, hash, RunCompletion::Kind::kCrashed, ""};
  if (has_result(hash)) {
    c.kind = RunCompletion::Kind::kFinished;
    return c;
  }
  const std::string id = task_id(job.id, task);
  if (const auto record = read_worker_record(run_dir(hash)); record && record->task == id) {
    c.kind = record->kind;
    c.reason = record->reason;
    return c;
  }
  const campaign::internal::ProgramResult r = campaign::internal::run_program({"scontrol", "-o", "show", "job", id});
  const std::string state = r.ok() ? scontrol_field(r.out, "JobState") : "";
  const std::string exit_code = r.ok() ? scontrol_field(r.out, "ExitCode") : "";
  const bool checkpointed = fs::exists(run_dir(hash) / "out.partial" / "checkpoint.bin");
  const std::string log = last_line(slurm_dir() / "logs" / (id + ".out"));
  c.reason = fmt::format("Slurm task {} ended {}{} before the run finished{}", id,
                         state.empty() ? "(state no longer known to Slurm)" : state,
                         exit_code.empty() ? "" : " (exit code " + exit_code + ")",
                         log.empty() ? "" : "; its log: " + log);
  if (checkpointed && (state == "TIMEOUT" || state == "PREEMPTED")) {
    c.kind = RunCompletion::Kind::kInterrupted;
    c.reason += "; resumes from its checkpoint";
  }
  return c;
}

}  // namespace flowarrest

