#include "cli/dump_command.h"
#include "cli/help_text.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <iostream>
#include <optional>
#include <stdexcept>

#include "cli/input_errors.h"
#include "db/dump.h"
#include "db/store.h"

namespace flowarrest::cli {
namespace {

// The dump goes to a temporary file beside --out, which takes its name only once the dump is
// whole: a dump that fails half-way leaves the previous one (the one committed to git) as it
// was.
class DumpFile {
 public:
  explicit DumpFile(const std::string& path) : path_(path), temporary_(fmt::format("{}.tmp.{}", path, ::getpid())) {
    out_.open(temporary_, std::ios::binary | std::ios::trunc);
    if (!out_) throw std::invalid_argument(fmt::format("campaign dump: --out {}: cannot write: {}", path, std::strerror(errno)));
  }
  ~DumpFile() {
    std::error_code ignored;
    if (!published_) std::filesystem::remove(temporary_, ignored);
  }
  DumpFile(const DumpFile&) = delete;
  DumpFile& operator=(const DumpFile&) = delete;

  std::ostream& stream() { return out_; }
  // The error, or nothing once the dump has its name.
  std::optional<std::string> publish() {
    out_.close();
    if (!out_) return fmt::format("{}: cannot write the dump: {}", path_, std::strerror(errno));
    std::error_code ec;
    std::filesystem::rename(temporary_, path_, ec);
    if (ec) return fmt::format("{}: cannot write the dump: {}", path_, ec.message());
    published_ = true;
    return std::nullopt;
  }

 private:
  std::string path_, temporary_;
  std::ofstream out_;
  bool published_ = false;
};

int write_failure(const std::string& message) {
  std::cerr << "error: " << message << "\n";
  return 1;
}

int dump_to_standard_output(const std::string& db_path, const db::DumpOptions& options) {
  db::dump_database(db_path, std::cout, options);
  std::cout.flush();
  if (!std::cout) return write_failure(fmt::format("cannot write the dump to standard output: {}", std::strerror(errno)));
  return 0;
}

int dump_to_file(const std::string& db_path, const std::string& out, const db::DumpOptions& options) {
  DumpFile file(out);
  db::dump_database(db_path, file.stream(), options);
  if (const auto error = file.publish()) return write_failure(*error);
  return 0;
}

void print_restored(const DumpCommandOptions& o) {
  const db::Store store = db::Store::open(o.db_path, db::Store::Mode::kReadOnly);
  for (const std::string& name : store.campaign_names()) {
    const db::StatusCounts c = store.counts(*store.find_campaign(name));
    std::cout << fmt::format("campaign '{}': {} runs queued, {} running, {} done, {} failed\n", name, c.queued,
                             c.running, c.done, c.failed);
  }
  std::cout << fmt::format("restored {} from {}; continue with: flowarrest campaign resume --db {}\n", o.db_path,
                           o.dump_path, o.db_path);
}

}  // namespace

void add_dump_commands(CLI::App& campaign, DumpCommandOptions& o) {
  CLI::App* dump = add_described_subcommand(
      campaign, "dump", "Write the database as diffable SQL text, to commit",
      "Write the database as SQL text, one INSERT a row, the same bytes for the same database, to commit a "
              "campaign's state to git; `campaign restore` makes a database of it again (run directories and "
              "checkpoints are not in it)");
  dump->add_option("--db", o.db_path, "Results database (SQLite), opened read-only: a campaign may be running on it")
      ->required();
  dump->add_option("--out", o.out,
                   "Write the dump to this file, replaced only once the dump is whole (default: standard output)");
  dump->add_flag("--no-timeseries", o.no_timeseries,
                 "Leave the runs' time series out: most of a dump's size, and a database restored from it has none");
  CLI::App* restore = add_described_subcommand(
      campaign, "restore", "Make a new database from a dump",
      "Make a new database from a dump (schema of the dump's version, then migrated to this build's); "
                 "`campaign resume --db NEW` then goes on with the campaign, running again the runs that were "
                 "running when it was dumped");
  restore->add_option("DUMP", o.dump_path, "The dump (from campaign dump)")->required();
  restore->add_option("--db", o.db_path, "The database to create; refused if it exists")->required();
}

int campaign_dump(const DumpCommandOptions& o) {
  return exit_status_of([&] {
    db::DumpOptions options;
    options.timeseries = !o.no_timeseries;
    return o.out.empty() ? dump_to_standard_output(o.db_path, options) : dump_to_file(o.db_path, o.out, options);
  });
}

int campaign_restore(const DumpCommandOptions& o) {
  return exit_status_of([&] {
    db::restore_database(o.dump_path, o.db_path);
    print_restored(o);
    return 0;
  });
}

}  // namespace flowarrest::cli
