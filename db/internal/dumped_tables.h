#pragma once
// Which tables a campaign dump holds, and in which order.
#include <SQLiteCpp/Database.h>

#include <string>
#include <vector>

namespace flowarrest::db::internal {

// The tables of the database's schema whose rows a dump holds, each after the tables it
// references, so that its rows can be inserted in that order with foreign keys checked. The
// tables the database derives are left out: they are rebuilt as the rows go in. Throws
// std::logic_error for a table this list does not know, so that a migration adding one
// cannot leave it out of dumps unnoticed.
std::vector<std::string> dumped_tables(const SQLite::Database& db);

}  // namespace flowarrest::db::internal
