#include "reports/gnuplot.h"

#include <cstdlib>
#include <fcntl.h>
#include <fmt/format.h>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <system_error>
#include <unistd.h>

namespace flowarrest::reports {

namespace fs = std::filesystem;

namespace {

// A private directory under the system temporary directory, removed on scope exit.
class TempDir {
 public:
  TempDir() {
    std::string pattern = (fs::temp_directory_path() / "flowarrest-gnuplot-XXXXXX").string();
    if (!::mkdtemp(pattern.data())) {
      throw std::system_error(errno, std::generic_category(), "cannot create a temporary directory for gnuplot");
    }
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw fs::filesystem_error("cannot write", path, std::make_error_code(std::errc::io_error));
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void write_atomically(const fs::path& path, const std::string& bytes) {
  const fs::path temp = path.parent_path() / fmt::format(".{}.tmp.{}", path.filename().string(), ::getpid());
  try {
    write_file(temp, bytes);
    fs::rename(temp, path);
  } catch (...) {
    std::error_code ignored;
    fs::remove(temp, ignored);
    throw;
  }
}

// Runs `gnuplot script.gp` in `dir`, output to dir/gnuplot.log; returns the exit status.
int run_gnuplot(const fs::path& gnuplot, const fs::path& dir) {
  const std::string exe = gnuplot.string(), dir_text = dir.string(), log = (dir / "gnuplot.log").string();
  const pid_t pid = ::fork();
  if (pid < 0) throw GnuplotError("gnuplot: cannot start a process");
  if (pid == 0) {
    if (::chdir(dir_text.c_str()) != 0) ::_exit(126);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    const int null_in = ::open("/dev/null", O_RDONLY);
    if (fd < 0 || null_in < 0) ::_exit(126);
    ::dup2(null_in, 0);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    char* const argv[] = {const_cast<char*>("gnuplot"), const_cast<char*>("script.gp"), nullptr};
    ::execv(exe.c_str(), argv);
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw GnuplotError("gnuplot: lost its process");
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string first_line(const std::string& text) {
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.find_first_not_of(" \t^") != std::string::npos) return line;
  }
  return "no message";
}

}  // namespace

std::optional<fs::path> find_gnuplot() {
  const char* path = std::getenv("PATH");
  if (!path) return std::nullopt;
  std::istringstream dirs(path);
  for (std::string dir; std::getline(dirs, dir, ':');) {
    if (dir.empty()) continue;
    const fs::path candidate = fs::path(dir) / "gnuplot";
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec) && ::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return std::nullopt;
}

std::string gnuplot_quote(const std::string& text) {
  std::string quoted = "'";
  for (char c : text) {
    if (c == '\'') {
      quoted += "''";
    } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      quoted += ' ';
    } else {
      quoted += c;
    }
  }
  return quoted + "'";
}

std::vector<fs::path> render(const Plot& plot, const fs::path& out_dir, const std::string& name) {
  const auto gnuplot = find_gnuplot();
  if (!gnuplot) throw GnuplotError("gnuplot not found on PATH: install gnuplot (Debian: gnuplot-nox) to draw figures");
  TempDir temp;
  for (std::size_t k = 0; k < plot.data.size(); ++k) write_file(temp.path() / fmt::format("d{}.dat", k), plot.data[k]);
  std::string script;
  const std::string size = fmt::format("{},{}", plot.width, plot.height);
  script += fmt::format(
      "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {{\n"
      "  set terminal pngcairo size {0} noenhanced font ',11'\n"
      "}} else {{\n"
      "  set terminal png size {0} noenhanced\n"
      "}}\n"
      "set output 'out.png'\n",
      size);
  script += plot.script;
  script += "\nunset multiplot\nunset output\nreset\n";
  script += fmt::format("set terminal svg size {} noenhanced font 'sans,11' background rgb 'white'\nset output 'out.svg'\n", size);
  script += plot.script;
  script += "\nunset multiplot\nunset output\n";
  write_file(temp.path() / "script.gp", script);
  const int status = run_gnuplot(*gnuplot, temp.path());
  const std::string log = read_file(temp.path() / "gnuplot.log");
  if (status != 0) {
    throw GnuplotError(fmt::format("gnuplot failed drawing '{}' (status {}): {}", name, status, first_line(log)));
  }
  std::vector<fs::path> written;
  for (const char* ext : {"png", "svg"}) {
    const fs::path produced = temp.path() / fmt::format("out.{}", ext);
    std::error_code ec;
    if (!fs::exists(produced, ec) || fs::file_size(produced, ec) == 0) {
      throw GnuplotError(fmt::format("gnuplot wrote no {} for '{}': {}", ext, name, first_line(log)));
    }
    const fs::path target = out_dir / fmt::format("{}.{}", name, ext);
    write_atomically(target, read_file(produced));
    written.push_back(target);
  }
  return written;
}

}  // namespace flowarrest::reports
