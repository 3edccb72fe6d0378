#pragma once
// Every failure leaves the store as a one-line StoreError that starts with the database file,
// so that the command line can print it as it is.
#include <SQLiteCpp/Exception.h>

#include <string>

#include "db/store.h"

namespace flowarrest::db::internal {

StoreError store_error(const std::string& path, const std::string& message);

// Runs `body`, turning SQLite's exceptions into StoreError naming `path`.
template <typename Body>
auto guarded(const std::string& path, Body&& body) -> decltype(body()) {
  try {
    return body();
  } catch (const SQLite::Exception& e) {
    throw store_error(path, e.what());
  }
}

}  // namespace flowarrest::db::internal
