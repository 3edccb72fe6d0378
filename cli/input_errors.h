#pragma once
// The commands' shared rule for bad input: a one-line "error: ..." on stderr and exit status 2
// for a bad config, database, argument or path.
#include <filesystem>
#include <iostream>
#include <stdexcept>

#include "db/store.h"
#include "engine/run_config.h"

namespace flowarrest::cli {

template <class Body>
int exit_status_of(Body&& body) {
  try {
    return body();
  } catch (const ConfigError& e) {
    std::cerr << "error: " << e.what() << "\n";
  } catch (const db::StoreError& e) {
    std::cerr << "error: " << e.what() << "\n";
  } catch (const std::invalid_argument& e) {
    std::cerr << "error: " << e.what() << "\n";
  } catch (const std::filesystem::filesystem_error& e) {
    std::cerr << "error: " << e.what() << "\n";
  }
  return 2;
}

}  // namespace flowarrest::cli
