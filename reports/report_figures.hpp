#pragma once
// The report's figures, drawn by gnuplot (svg terminal) as a subprocess: a script file
// with the data inline is written to the figures folder and run there; the SVG it writes
// is embedded in index.html and linked from index.md. This file only writes gnuplot
// scripts and runs them; it does no drawing of its own.

#include <string>
#include <vector>

#include "reports/report.hpp"

namespace multigoal {

struct Figure {
  std::string name;   // file stem, e.g. "workspace-LIN-12A"
  std::string file;   // relative to the report folder ("figures/NAME.svg"); empty when not drawn
  std::string svg;    // the SVG gnuplot wrote
  std::string note;   // why it was not drawn
  bool drawn() const { return !file.empty(); }
};

class GnuplotRunner {
 public:
  // program: "gnuplot" (PATH lookup) or a path; empty: plotting disabled.
  GnuplotRunner(std::string program, std::string figures_dir, double timeout_s);

  // Writes figures_dir/NAME.gp (the script must `set output "NAME.svg"`), runs gnuplot on
  // it in figures_dir and checks its exit status and the SVG. Never throws for gnuplot's
  // failures: they become the figure's note. After the program was not found, no further
  // attempt is made.
  Figure draw(const std::string& name, const std::string& script);

  bool disabled() const { return program_.empty(); }
  bool available() const { return !disabled() && !missing_; }
  // The note for a figure that could not be drawn because of the program itself.
  std::string unavailable_note() const;

 private:
  std::string program_, dir_;
  double timeout_s_;
  bool missing_ = false;
};

// The script's first lines: the svg terminal of this size, UTF-8, output to svg_file.
std::string svg_terminal(int width, int height, const std::string& svg_file);

// A file-name-safe stem from an instance name or label.
std::string figure_stem(const std::string& text);

// The arm's joint angles at time t, by cubic Hermite interpolation of the samples
// (positions and their velocities); clamped to [t_0, t_end].
Vec2 joint_angles_at(const SampledTrajectory& traj, double t);

// Figure 4 of the paper: waypoints numbered, start and goal, the end-effector path and
// the arm at every passage time, equal axis scales.
std::string workspace_script(const InstanceReport& inst, const ReportEntry& entry, const std::string& svg_file);
// Figure 2 of the paper: joint velocities and torques against time, passage times marked.
std::string motion_script(const InstanceReport& inst, const ReportEntry& entry, const std::string& svg_file);
// A Dolan-More performance profile drawn as steps; log_tau for a logarithmic tau axis.
std::string profile_script(const std::vector<ProfileCurve>& curves, const std::string& title,
                           const std::string& xlabel, bool log_tau, const std::string& svg_file);

// The SVG ready to sit inline in an HTML page: no XML prolog, ids prefixed so that
// several figures in one page do not share them, the given accessible title.
std::string inline_svg(const std::string& svg, const std::string& id_prefix, const std::string& title);

// A figure in the page: the SVG inline in a <figure> of class `cls` with its caption, or
// the note saying why it was not drawn; in Markdown, a link to its file, or the note.
std::string html_figure(const Figure& f, const std::string& cls, const std::string& caption);
std::string md_figure(const Figure& f, const std::string& caption);

}  // namespace multigoal
