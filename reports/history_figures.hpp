#pragma once
// The trend plots of a bench history (report --db): gnuplot scripts made from
// HistoryData, drawn by the report's GnuplotRunner into DIR/figures and inlined in the
// dashboard. The x axis is the run, labelled with its id, commit and date.

#include <string>
#include <vector>

#include "reports/history_report.hpp"
#include "reports/report_figures.hpp"

namespace multigoal {

// Per method: the shifted geometric mean of time (log scale) and the number of tasks at
// the best known energy, against the run; runs with flags marked by a red bar.
std::string method_trend_script(const HistoryData& data, const std::vector<MethodTrend>& trends,
                                const std::string& svg_file);
// One task: energy and time against the run, flagged runs as red points, and where a
// flag would begin (HistoryCell::energy_flag_above, time_flag_above_s) as a dashed line.
std::string task_trend_script(const HistoryData& data, const HistoryRow& row, const std::string& svg_file);

struct HistoryFigures {
  Figure methods;
  std::vector<Figure> tasks;  // parallel to data.rows
  std::string note;           // why figures are missing (gnuplot absent or disabled); empty otherwise
};

// gnuplot: the program, or empty for no figures (then every Figure is left unnamed).
HistoryFigures draw_history_figures(const HistoryData& data, const std::string& gnuplot, const std::string& out_dir,
                                    double timeout_s);

}  // namespace multigoal
