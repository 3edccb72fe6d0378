#pragma once
// `flowarrest campaign dump|restore`: a campaign database as deterministic SQL text
// (db/dump.h), to commit to git, and a new database made from such a text, for `campaign
// resume` to go on with on another machine.
#include <CLI/CLI.hpp>
#include <string>

namespace flowarrest::cli {

struct DumpCommandOptions {
  std::string db_path;    // dump: the database read; restore: the one created
  std::string out;        // dump: empty for standard output
  bool no_timeseries = false;
  std::string dump_path;  // restore
};

// Adds `dump` and `restore` to the `campaign` command.
void add_dump_commands(CLI::App& campaign, DumpCommandOptions& options);
// 0 done; 2 bad input (a database that cannot be read, an --out that cannot be created); 1 the
// dump could not be written whole (a full disk, a closed pipe), in which case --out is left as
// it was.
int campaign_dump(const DumpCommandOptions& o);
// 0 done; 2 bad input (a dump that cannot be restored, a --db that exists), with nothing left
// at --db.
int campaign_restore(const DumpCommandOptions& o);

}  // namespace flowarrest::cli
