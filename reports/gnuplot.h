#pragma once
// Rendering a figure with gnuplot (found on PATH; Debian gnuplot-nox) to PNG and SVG.
// The figure's data go to files in a private temporary directory, where gnuplot runs, so the
// script only ever names them by their fixed relative names ('d0.dat', 'd1.dat', ...); no user
// data reaches a shell. Text from the database (titles) goes through gnuplot_quote().
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace flowarrest::reports {

// gnuplot is missing or failed; the message is one line and names gnuplot.
class GnuplotError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The gnuplot executable on PATH, if any.
std::optional<std::filesystem::path> find_gnuplot();

// A gnuplot single-quoted string literal of `text` (control characters become spaces).
std::string gnuplot_quote(const std::string& text);

struct Plot {
  // Contents of the data files, referenced in the script as 'd0.dat', 'd1.dat', ...
  std::vector<std::string> data;
  // The commands that draw the figure (labels, ranges, plot or multiplot); the terminal and
  // output are set by render(), which runs the script once per format. Text is not enhanced.
  std::string script;
  int width = 900, height = 650;  // pixels (PNG) and SVG units
};

// Writes out_dir/NAME.png (pngcairo, or png when gnuplot lacks cairo) and out_dir/NAME.svg,
// each atomically (a temporary file in out_dir, then renamed). Returns the two paths.
// Throws GnuplotError when gnuplot is missing or fails, std::filesystem::filesystem_error
// when out_dir cannot be written.
std::vector<std::filesystem::path> render(const Plot& plot, const std::filesystem::path& out_dir,
                                          const std::string& name);

}  // namespace flowarrest::reports
