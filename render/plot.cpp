#include "render/plot.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/core/error.hpp"

namespace scree::render {

namespace {
// a gnuplot single-quoted string: only '' needs escaping
std::string quote(const std::string& s) {
  std::string r = "'";
  for (char c : s) {
    if (c == '\'')
      r += "''";
    else if (c == '\n')
      r += ' ';
    else
      r += c;
  }
  return r + "'";
}
}  // namespace

std::string find_gnuplot() {
  if (const char* e = std::getenv("SCREE_GNUPLOT")) return ::access(e, X_OK) == 0 ? std::string(e) : std::string();
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    const std::string p = (dir.empty() ? "." : dir) + "/gnuplot";
    if (::access(p.c_str(), X_OK) == 0) return p;
  }
  return "";
}

void plot(const PlotSpec& p) {
  if (p.series.empty()) throw Error("plot: nothing to plot (no series)");
  for (const auto& s : p.series)
    if (s.x.size() != s.y.size())
      throw Error("plot: series '" + s.label + "' has " + std::to_string(s.x.size()) + " x values and " + std::to_string(s.y.size()) + " y values");
  const std::string gp = find_gnuplot();
  if (gp.empty()) throw Error("plot: gnuplot not found (install Debian's gnuplot-nox, or set SCREE_GNUPLOT)");
  {
    std::ofstream probe(p.file, std::ios::binary | std::ios::app);
    if (!probe) throw Error("plot: cannot write '" + p.file + "': " + std::strerror(errno));
  }
  char dir_tmpl[] = "/tmp/scree_plot_XXXXXX";
  if (!::mkdtemp(dir_tmpl)) throw Error(std::string("plot: cannot make a temporary folder: ") + std::strerror(errno));
  const std::filesystem::path dir(dir_tmpl);
  struct Cleanup {
    std::filesystem::path d;
    ~Cleanup() {
      std::error_code ec;
      std::filesystem::remove_all(d, ec);
    }
  } cleanup{dir};
  const std::string data = (dir / "data.txt").string(), script = (dir / "plot.gp").string(), errs = (dir / "err.txt").string();
  {
    std::ofstream d(data);
    d.precision(10);
    for (const auto& s : p.series) {
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        if (std::isfinite(s.x[i]) && std::isfinite(s.y[i]))
          d << s.x[i] << ' ' << s.y[i] << '\n';
        else
          d << '\n';  // a gap
      }
      d << "\n\n";
    }
  }
  {
    std::ofstream g(script);
    g << "set terminal pngcairo size " << p.width << "," << p.height << " font 'sans,11' noenhanced\n"
      << "set output " << quote(p.file) << "\n"
      << "set grid lc rgb '#dddddd'\nset key top left box opaque\nset border lw 1\nset format x '%g'\nset format y '%g'\n";
    if (!p.title.empty()) g << "set title " << quote(p.title) << "\n";
    if (!p.xlabel.empty()) g << "set xlabel " << quote(p.xlabel) << "\n";
    if (!p.ylabel.empty()) g << "set ylabel " << quote(p.ylabel) << "\n";
    if (p.logy) g << "set logscale y\n";
    g << "plot ";
    for (std::size_t k = 0; k < p.series.size(); ++k) {
      const auto& s = p.series[k];
      g << (k ? ", " : "") << quote(data) << " index " << k << " using 1:2 with " << (p.points ? "linespoints pt 7 ps 0.6" : "lines") << " lw 2 dt "
        << (k % 4 + 1) << " title " << quote(s.label.empty() ? "series " + std::to_string(k + 1) : s.label);
    }
    g << "\nunset output\n";
  }
  const pid_t pid = ::fork();
  if (pid < 0) throw Error(std::string("plot: cannot start gnuplot: ") + std::strerror(errno));
  if (pid == 0) {
    std::FILE* e = std::freopen(errs.c_str(), "w", stderr);
    (void)e;
    std::FILE* o = std::freopen("/dev/null", "w", stdout);
    (void)o;
    ::execl(gp.c_str(), "gnuplot", script.c_str(), static_cast<char*>(nullptr));
    std::_Exit(127);
  }
  int st = 0;
  while (::waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  std::string msg;
  {
    std::ifstream e(errs);
    std::stringstream ss;
    ss << e.rdbuf();
    msg = ss.str();
    while (!msg.empty() && (msg.back() == '\n' || msg.back() == ' ')) msg.pop_back();
  }
  if (!WIFEXITED(st) || WEXITSTATUS(st) != 0) throw Error("plot: gnuplot failed writing '" + p.file + "'" + (msg.empty() ? "" : ": " + msg));
  std::error_code ec;
  if (std::filesystem::file_size(p.file, ec) == 0 || ec)
    throw Error("plot: gnuplot wrote nothing to '" + p.file + "'" + (msg.empty() ? "" : ": " + msg));
}

}  // namespace scree::render
