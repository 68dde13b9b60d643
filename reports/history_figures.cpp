#include "reports/history_figures.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>

#include "base/gnuplot_quote.hpp"
#include "reports/report_common.hpp"

namespace multigoal {

namespace {

const char* kLineColors[] = {"#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b",
                             "#e377c2", "#17becf", "#7f7f7f", "#bcbd22", "#1a55a0"};
const char* kFlagColor = "#d62728";

std::string precise_number(double v) { return format_number("%.9g", v); }

// The x axis: one tic per run (thinned to about 15 labels), "id commit date"; unlabelled
// for the upper panel (explicit tic labels ignore `set format`).
std::string run_axis(const HistoryData& d, bool labelled) {
  std::ostringstream s;
  const std::size_t n = d.runs.size();
  const std::size_t stride = std::max<std::size_t>(1, (n + 14) / 15);
  s << "set xrange [-0.5:" << precise_number(static_cast<double>(n) - 0.5) << "]\nset xtics rotate by -40 font \",9\" (";
  bool first = true;
  for (std::size_t k = 0; k < n; ++k) {
    if (k % stride != 0 && k + 1 != n) continue;
    const RunRecord& r = d.runs[k];
    const std::string label =
        labelled ? std::to_string(r.id) + " " + r.commit.substr(0, 7) + " " + r.started_at.substr(5, 5) : "";
    s << (first ? "" : ", ") << gnuplot_quote(label) << ' ' << k;
    first = false;
  }
  s << ")\n";
  return s.str();
}

// A datablock of (x, y) rows; `points` skips absent values.
std::string datablock(const std::string& name, const std::vector<std::pair<double, double>>& points) {
  std::string s = "$" + name + " << EOD\n";
  for (const auto& [x, y] : points) s += precise_number(x) + " " + precise_number(y) + "\n";
  return s + "EOD\n";
}

// One panel's plot command from (datablock, style) pairs, the empty ones left out; a panel
// with no data at all gets a fixed range and a word instead (gnuplot refuses to plot nothing).
std::string plot_command(const std::vector<std::pair<std::string, std::string>>& series,
                         const std::vector<bool>& has_data, const std::string& empty_text) {
  std::string plot;
  for (std::size_t i = 0; i < series.size(); ++i)
    if (has_data[i]) plot += (plot.empty() ? "plot " : ", ") + ("$" + series[i].first + " using 1:2 " + series[i].second);
  if (!plot.empty()) return plot + "\n";
  return "set yrange [0:1]\nset label 1 " + gnuplot_quote(empty_text) +
         " at graph 0.5, graph 0.5 center\nplot NaN notitle\nunset label 1\nset autoscale y\n";
}

}  // namespace

std::string method_trend_script(const HistoryData& d, const std::vector<MethodTrend>& trends,
                                const std::string& svg_file) {
  std::ostringstream s;
  s << svg_terminal(900, 620, svg_file);
  std::vector<std::pair<std::string, std::string>> time_series, best_series;
  std::vector<bool> time_data, best_data;
  for (std::size_t i = 0; i < trends.size(); ++i) {
    const MethodTrend& m = trends[i];
    std::vector<std::pair<double, double>> t, b;
    for (std::size_t k = 0; k < m.sgm_time_s.size(); ++k) {
      if (m.sgm_time_s[k]) t.push_back({static_cast<double>(k), std::max(*m.sgm_time_s[k], 1e-3)});
      if (m.tasks[k] > 0) b.push_back({static_cast<double>(k), static_cast<double>(m.at_best[k])});
    }
    const std::string color = kLineColors[i % (sizeof kLineColors / sizeof *kLineColors)];
    s << datablock("t" + std::to_string(i), t) << datablock("b" + std::to_string(i), b);
    const std::string style = "with linespoints pt 7 ps 0.6 lw 1.5 lc rgb \"" + color + "\"";
    time_series.push_back({"t" + std::to_string(i), style + " title " + gnuplot_quote(m.method)});
    best_series.push_back({"b" + std::to_string(i), style + " notitle"});  // one legend for both panels
    time_data.push_back(!t.empty());
    best_data.push_back(!b.empty());
  }
  // Fixed margins: both panels share the run axis, aligned whatever their tic labels.
  s << "set multiplot layout 2,1 margins 0.09,0.78,0.17,0.93 spacing 0,0.05 title "
    << gnuplot_quote("suite " + d.suite + ": per method, per run") << "\n";
  s << run_axis(d, false) << "set grid ytics lc rgb \"#e0e0e0\"\nset key outside right top font \",10\"\n";
  for (std::size_t k = 0; k < d.runs.size(); ++k)
    if (k < d.run_flags.size() && d.run_flags[k] > 0)
      s << "set arrow from " << k << ", graph 0 to " << k << ", graph 1 nohead back lw 8 lc rgb \"#f6c4c4\"\n";
  s << "set logscale y\nset ylabel \"time, shifted geometric mean [s]\"\n"
    << plot_command(time_series, time_data, "no times");
  s << "unset logscale y\n" << run_axis(d, true) << "set ylabel \"tasks at the best known energy\"\nset yrange [0:*]\n"
    << plot_command(best_series, best_data, "no energies");
  s << "unset multiplot\n";
  return s.str();
}

std::string task_trend_script(const HistoryData& d, const HistoryRow& row, const std::string& svg_file) {
  std::vector<std::pair<double, double>> energy, energy_flag, energy_above, time, time_flag, time_above;
  for (std::size_t k = 0; k < row.cells.size(); ++k) {
    const HistoryCell& c = row.cells[k];
    const double x = static_cast<double>(k);
    if (!c.present) continue;
    auto flagged = [&c](const char* kind) {
      return std::any_of(c.flags.begin(), c.flags.end(), [kind](const Regression& r) { return r.kind == kind; });
    };
    if (c.energy) energy.push_back({x, *c.energy});
    if (c.energy && flagged("energy")) energy_flag.push_back({x, *c.energy});
    if (c.energy_flag_above) energy_above.push_back({x, *c.energy_flag_above});
    if (c.time_s) time.push_back({x, *c.time_s});
    if (c.time_s && (flagged("time") || flagged("failed"))) time_flag.push_back({x, *c.time_s});
    if (c.time_flag_above_s) time_above.push_back({x, *c.time_flag_above_s});
  }
  std::ostringstream s;
  s << svg_terminal(620, 420, svg_file);
  s << datablock("e", energy) << datablock("ef", energy_flag) << datablock("ea", energy_above) << datablock("t", time)
    << datablock("tf", time_flag) << datablock("ta", time_above);
  const int flagged = flagged_runs(row);
  const std::string title = row.instance + " / " + row.method + (row.seed ? " / seed " + std::to_string(*row.seed) : "") +
                            (flagged ? " (flagged in " + std::to_string(flagged) + " run" + (flagged == 1 ? "" : "s") + ")"
                                     : "");
  s << "set multiplot layout 2,1 margins 0.14,0.92,0.2,0.9 spacing 0,0.06 title " << gnuplot_quote(title)
    << " font \",11\"\n";
  s << run_axis(d, false) << "set grid ytics lc rgb \"#e0e0e0\"\nset key top left horizontal font \",9\"\n";
  const std::string line = "with linespoints pt 7 ps 0.5 lw 1.5 lc rgb \"#1f77b4\"";
  const std::string above = "with lines dt 2 lw 1 lc rgb \"#888888\" title \"flag above\"";
  const std::string flag = std::string("with points pt 7 ps 1.3 lc rgb \"") + kFlagColor + "\" title \"flagged\"";
  s << "set ylabel \"energy\"\n"
    << plot_command({{"e", line + " title \"energy\""}, {"ea", above}, {"ef", flag}},
                    {!energy.empty(), !energy_above.empty(), !energy_flag.empty()}, "no solution in these runs");
  s << run_axis(d, true) << "set ylabel \"time [s]\"\n"
    << plot_command({{"t", line + " title \"time\""}, {"ta", above}, {"tf", flag}},
                    {!time.empty(), !time_above.empty(), !time_flag.empty()}, "no times");
  s << "unset multiplot\n";
  return s.str();
}

HistoryFigures draw_history_figures(const HistoryData& d, const std::string& gnuplot, const std::string& out_dir,
                                    double timeout_s) {
  HistoryFigures figs;
  figs.tasks.resize(d.rows.size());
  if (gnuplot.empty()) return figs;
  const std::string fig_dir = out_dir + "/figures";
  std::error_code ec;
  std::filesystem::create_directories(fig_dir, ec);
  GnuplotRunner gp(gnuplot, fig_dir, timeout_s);
  figs.methods = gp.draw("history-methods", method_trend_script(d, method_trends(d), "history-methods.svg"));
  std::set<std::string> stems;
  for (std::size_t i = 0; i < d.rows.size() && gp.available(); ++i) {
    const HistoryRow& row = d.rows[i];
    std::string stem = "history-" + figure_stem(row.instance + "-" + row.method +
                                                (row.seed ? "-" + std::to_string(*row.seed) : ""));
    for (int n = 2; !stems.insert(stem).second; ++n) stem += "-" + std::to_string(n);
    figs.tasks[i] = gp.draw(stem, task_trend_script(d, row, stem + ".svg"));
  }
  if (!gp.available()) {
    figs.note = gp.unavailable_note();
    for (auto& f : figs.tasks) f = Figure{};
  }
  return figs;
}

}  // namespace multigoal
