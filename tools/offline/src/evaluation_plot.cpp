#include "ropetrack/offline/evaluation_plot.hpp"

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <stdexcept>

namespace ropetrack::offline {
namespace {

// gnuplot reads the script on its stdin: single quotes in a path or title would end its strings.
std::string quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

}  // namespace

void plot_evaluation(const Evaluation& ev, const std::string& png, const std::string& title) {
  if (ev.timestamps.empty()) throw std::runtime_error(png + ": nothing to plot (no matched frame)");
  const std::filesystem::path parent = std::filesystem::absolute(png).parent_path();
  if (!std::filesystem::is_directory(parent))
    throw std::runtime_error(png + ": its folder " + parent.string() + " does not exist");
  // 2>&1: gnuplot's own complaints go to our stderr through the shell, with its exit status.
  FILE* gp = ::popen("gnuplot 2>&1", "w");
  if (!gp) throw std::runtime_error("--plot: cannot start gnuplot");
  std::string s;
  s += "set terminal pngcairo size 1200,700 font 'DejaVu Sans,10'\n";
  s += "set output " + quoted(png) + "\n";
  s += "$data << EOD\n";
  const double t0 = ev.timestamps.front();
  for (size_t i = 0; i < ev.timestamps.size(); ++i) {
    char line[160];
    const bool flipped = i < ev.flipped.size() && ev.flipped[i];
    std::snprintf(line, sizeof line, "%.4f %.3f %.3f %.2f %s\n", ev.timestamps[i] - t0, 1e3 * ev.node_error[i],
                  1e3 * ev.curve_error[i], i < ev.occluded_fraction.size() ? 100.0 * ev.occluded_fraction[i] : 0.0,
                  flipped ? "1" : "0");
    // A blank line breaks gnuplot's lines: a stretch without a state is a gap, not a slope.
    if (i > 0 && ev.timestamps[i] - ev.timestamps[i - 1] > 0.1) s += "\n";
    s += line;
  }
  s += "EOD\n";
  s += "set multiplot layout 2,1 title " + quoted(title) + "\n";
  s += "set size 1,0.68\nset origin 0,0.32\nset grid\nset ylabel 'error (mm)'\nset format x ''\n";
  s += "set key top left\n";
  s += "plot $data using 1:2 with lines lw 1.5 lc rgb '#d95f02' title 'node error', "
       "$data using 1:3 with lines lw 1.5 lc rgb '#1b9e77' title 'curve error', "
       "$data using 1:($5 > 0 ? $2 : 1/0) with points pt 7 ps 0.5 lc rgb '#e7298a' title 'order flipped'\n";
  s += "set size 1,0.32\nset origin 0,0\nset format x '%g'\nset xlabel 'time since the first scored frame (s)'\n";
  s += "set ylabel 'occluded (%)'\nset yrange [0:100]\nunset key\n";
  s += "plot $data using 1:4 with filledcurves y1=0 lc rgb '#7570b3' fs solid 0.4\n";
  s += "unset multiplot\n";
  std::fwrite(s.data(), 1, s.size(), gp);
  const int status = ::pclose(gp);
  if (status == -1 || !WIFEXITED(status)) throw std::runtime_error("--plot: gnuplot did not finish");
  if (WEXITSTATUS(status) == 127)
    throw std::runtime_error("--plot needs gnuplot: sudo apt install gnuplot-nox (scripts/setup.sh installs it)");
  if (WEXITSTATUS(status) != 0) throw std::runtime_error("--plot: gnuplot failed writing " + png);
  if (!std::filesystem::exists(png) || std::filesystem::file_size(png) == 0)
    throw std::runtime_error("--plot: gnuplot wrote no " + png);
}

}  // namespace ropetrack::offline
