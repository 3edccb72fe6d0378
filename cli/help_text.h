#pragma once
// Help as git and cargo give it: a subcommand has one short line in its parent's list, and
// its details in its own --help.
#include <CLI/CLI.hpp>

#include <string>

namespace flowarrest::cli {

// The widest line a help listing may print: its 30-column name field plus the line.
inline constexpr std::size_t kHelpLineWidth = 100;

// parent's subcommand `name`, listed with `line` (at most 70 characters) and with `details`,
// wrapped, under its own usage and options.
CLI::App* add_described_subcommand(CLI::App& parent, const std::string& name, const std::string& line,
                                   const std::string& details = "");

// text wrapped at word boundaries to lines of at most width characters.
std::string wrap_words(const std::string& text, std::size_t width);

}  // namespace flowarrest::cli
