#include "campaign/worker_record.h"

#include <array>
#include <fstream>
#include <nlohmann/json.hpp>
#include <utility>

#include "campaign/text_file.h"

namespace flowarrest {

namespace {

constexpr std::array<std::pair<RunCompletion::Kind, const char*>, 5> kKinds{{
    {RunCompletion::Kind::kFinished, "finished"},
    {RunCompletion::Kind::kRunFailed, "run_failed"},
    {RunCompletion::Kind::kInterrupted, "interrupted"},
    {RunCompletion::Kind::kCrashed, "crashed"},
    {RunCompletion::Kind::kNoSpace, "no_space"},
}};

}  // namespace

void write_worker_record(const std::filesystem::path& run_dir, const WorkerRecord& record) {
  const char* kind = "crashed";
  for (const auto& [k, name] : kKinds) {
    if (k == record.kind) kind = name;
  }
  const nlohmann::json j{{"task", record.task}, {"kind", kind},         {"reason", record.reason},
                         {"node", record.node}, {"restarts", record.restarts}};
  write_atomically((run_dir / "worker.json").string(), j.dump() + "\n");
}

std::optional<WorkerRecord> read_worker_record(const std::filesystem::path& run_dir) {
  std::ifstream in(run_dir / "worker.json");
  if (!in) return std::nullopt;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    WorkerRecord r;
    r.task = j.at("task").get<std::string>();
    r.reason = j.at("reason").get<std::string>();
    r.node = j.value("node", std::string());
    r.restarts = j.value("restarts", 0);
    const std::string kind = j.at("kind").get<std::string>();
    for (const auto& [k, name] : kKinds) {
      if (kind == name) r.kind = k;
    }
    return r;
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

NodeTally tally_nodes(const std::filesystem::path& work_dir, const std::vector<std::string>& hashes) {
  NodeTally tally;
  for (const std::string& hash : hashes) {
    const auto record = read_worker_record(work_dir / hash);
    if (!record) continue;
    ++tally.runs_by_node[record->node];
    if (record->restarts > 0) ++tally.requeued;
  }
  return tally;
}

}  // namespace flowarrest
