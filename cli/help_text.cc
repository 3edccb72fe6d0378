#include "cli/help_text.h"

#include <sstream>
#include <stdexcept>

namespace flowarrest::cli {

std::string wrap_words(const std::string& text, std::size_t width) {
  std::istringstream words(text);
  std::string out, line, word;
  while (words >> word) {
    if (!line.empty() && line.size() + 1 + word.size() > width) {
      out += line + "\n";
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
  }
  return out + line;
}

CLI::App* add_described_subcommand(CLI::App& parent, const std::string& name, const std::string& line,
                                   const std::string& details) {
  // The listing's name column is 30 wide; a longer line would be a paragraph again.
  if (line.size() + 30 > kHelpLineWidth) throw std::logic_error("help line of '" + name + "' is too long: " + line);
  CLI::App* sub = parent.add_subcommand(name, line);
  if (!details.empty()) sub->footer("\n" + wrap_words(details, kHelpLineWidth - 10));
  return sub;
}

}  // namespace flowarrest::cli
