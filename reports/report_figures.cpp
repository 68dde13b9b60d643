#include "reports/report_figures.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>

#include "base/gnuplot_quote.hpp"
#include "model/robot_model.hpp"
#include "reports/report_common.hpp"

namespace multigoal {

namespace {

std::string read_file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}


std::string num(double v) { return format_number("%.7g", v); }

constexpr double kPi = 3.14159265358979323846;

const char* kColors[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
                         "#8c564b", "#e377c2", "#17becf", "#7f7f7f", "#bcbd22"};


std::string entry_caption(const InstanceReport& inst, const ReportEntry& e) {
  return inst.name + ": " + e.label + ", J = " + format_number("%.6f", e.result.energy) +
         (e.verified ? "" : " (not verified)");
}

// Sample indices to plot: every sample up to about 1200, else evenly thinned (the last kept);
// invisible at figure resolution and it keeps the inline SVGs small.
std::vector<std::size_t> plot_indices(std::size_t n) {
  std::vector<std::size_t> idx;
  const std::size_t stride = std::max<std::size_t>(1, (n + 1199) / 1200);
  for (std::size_t i = 0; i < n; i += stride) idx.push_back(i);
  if (n > 0 && idx.back() != n - 1) idx.push_back(n - 1);
  return idx;
}

struct Bounds {
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  void add(const Vec2& p) {
    x0 = std::min(x0, p[0]);
    x1 = std::max(x1, p[0]);
    y0 = std::min(y0, p[1]);
    y1 = std::max(y1, p[1]);
  }
};

}  // namespace

std::string svg_terminal(int width, int height, const std::string& svg_file) {
  return "set terminal svg size " + std::to_string(width) + "," + std::to_string(height) +
         " noenhanced font \"sans-serif,12\" background \"#ffffff\"\n"
         "set encoding utf8\n"
         "set output " + gnuplot_quote(svg_file) + "\n";
}

GnuplotRunner::GnuplotRunner(std::string program, std::string figures_dir, double timeout_s)
    : program_(std::move(program)), dir_(std::move(figures_dir)), timeout_s_(timeout_s) {}

std::string GnuplotRunner::unavailable_note() const {
  if (disabled()) return "figures not drawn: plotting disabled (--no-plots)";
  return "figures not drawn: gnuplot not available (apt-get install gnuplot-nox)";
}

Figure GnuplotRunner::draw(const std::string& name, const std::string& script) {
  Figure fig;
  fig.name = name;
  if (!available()) {
    fig.note = unavailable_note();
    return fig;
  }
  const std::string script_path = dir_ + "/" + name + ".gp";
  const std::string log_path = dir_ + "/" + name + ".log";
  const std::string svg_path = dir_ + "/" + name + ".svg";
  {
    std::ofstream out(script_path);
    out << script;
    if (!out.flush()) {
      fig.note = "figure not drawn: cannot write " + script_path;
      return fig;
    }
  }
  std::remove(svg_path.c_str());

  // Everything the child needs, prepared before fork.
  const std::string script_name = name + ".gp";
  std::vector<char*> argv{const_cast<char*>(program_.c_str()), const_cast<char*>(script_name.c_str()), nullptr};
  int report_pipe[2];
  if (::pipe2(report_pipe, O_CLOEXEC) != 0) {
    fig.note = std::string("figure not drawn: pipe: ") + std::strerror(errno);
    return fig;
  }
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(report_pipe[0]);
    ::close(report_pipe[1]);
    fig.note = std::string("figure not drawn: fork: ") + std::strerror(errno);
    return fig;
  }
  if (pid == 0) {
    int err = 0;
    if (::chdir(dir_.c_str()) != 0) {
      err = errno;
    } else {
      const int in = ::open("/dev/null", O_RDONLY);
      const int log = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (in >= 0) ::dup2(in, 0);
      if (log >= 0) {
        ::dup2(log, 1);
        ::dup2(log, 2);
      }
      ::execvp(argv[0], argv.data());
      err = errno;
    }
    ssize_t ignored = ::write(report_pipe[1], &err, sizeof err);
    (void)ignored;
    ::_exit(127);
  }
  ::close(report_pipe[1]);
  int exec_errno = 0;
  ssize_t got;
  do got = ::read(report_pipe[0], &exec_errno, sizeof exec_errno);
  while (got < 0 && errno == EINTR);
  ::close(report_pipe[0]);

  int status = 0;
  bool timed_out = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s_);
  for (;;) {
    const pid_t w = ::waitpid(pid, &status, WNOHANG);
    if (w == pid || (w < 0 && errno != EINTR)) break;
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }

  if (got == static_cast<ssize_t>(sizeof exec_errno)) {
    if (exec_errno == ENOENT || exec_errno == EACCES || exec_errno == ENOTDIR) {
      missing_ = true;
      fig.note = unavailable_note();
    } else {
      fig.note = "figure not drawn: cannot run " + program_ + ": " + std::strerror(exec_errno);
    }
    std::remove(log_path.c_str());
    return fig;
  }
  const std::string log = read_file_text(log_path);
  std::string first_lines;
  {
    std::istringstream in(log);
    std::string line;
    for (int i = 0; i < 4 && std::getline(in, line);)
      if (!line.empty()) {
        first_lines += (first_lines.empty() ? "" : " / ") + line;
        ++i;
      }
  }
  if (timed_out) {
    fig.note = "figure not drawn: gnuplot took more than " + format_number("%g", timeout_s_) + " s";
    return fig;
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    fig.note = "figure not drawn: gnuplot failed (" +
               (WIFEXITED(status) ? "exit " + std::to_string(WEXITSTATUS(status))
                                  : "signal " + std::to_string(WTERMSIG(status))) +
               ")" + (first_lines.empty() ? "" : ": " + first_lines) + "; script " + script_path;
    return fig;
  }
  fig.svg = read_file_text(svg_path);
  if (fig.svg.find("<svg") == std::string::npos) {
    fig.note = "figure not drawn: gnuplot wrote no SVG (" + svg_path + ")";
    fig.svg.clear();
    return fig;
  }
  std::remove(log_path.c_str());
  fig.file = "figures/" + name + ".svg";
  return fig;
}

std::string figure_stem(const std::string& text) {
  std::string s;
  for (char c : text) s += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '.') ? c : '_';
  return s.empty() ? "_" : s;
}

Vec2 joint_angles_at(const SampledTrajectory& tr, double t) {
  const std::size_t n = tr.size();
  if (n == 0) return {0.0, 0.0};
  if (n == 1 || t <= tr.t.front()) return {tr.q1.front(), tr.q2.front()};
  if (t >= tr.t.back()) return {tr.q1.back(), tr.q2.back()};
  std::size_t i = std::upper_bound(tr.t.begin(), tr.t.end(), t) - tr.t.begin();  // t[i-1] <= t < t[i]
  i = std::min(std::max<std::size_t>(i, 1), n - 1);
  const double h = tr.t[i] - tr.t[i - 1];
  if (!(h > 0.0)) return {tr.q1[i], tr.q2[i]};
  const double s = (t - tr.t[i - 1]) / h;
  const double h00 = 2 * s * s * s - 3 * s * s + 1, h10 = s * s * s - 2 * s * s + s;
  const double h01 = -2 * s * s * s + 3 * s * s, h11 = s * s * s - s * s;
  return {h00 * tr.q1[i - 1] + h10 * h * tr.dq1[i - 1] + h01 * tr.q1[i] + h11 * h * tr.dq1[i],
          h00 * tr.q2[i - 1] + h10 * h * tr.dq2[i - 1] + h01 * tr.q2[i] + h11 * h * tr.dq2[i]};
}

std::string workspace_script(const InstanceReport& inst, const ReportEntry& entry, const std::string& svg_file) {
  const Instance& in = entry.result.instance;
  const RobotModel model(in.robot);
  const SampledTrajectory& tr = entry.result.trajectory;
  Bounds whole, zoom;  // the whole arm; the waypoints, start, goal and path
  whole.add({0.0, 0.0});
  std::ostringstream s;
  s << svg_terminal(1100, 600, svg_file);

  // the arm at every passage time: base -> elbow -> end-effector, blank line between arms
  s << "$arms << EOD\n";
  const std::size_t visits = std::min(entry.result.order.size(), entry.result.passage_times.size());
  for (std::size_t k = 0; k < visits; ++k) {
    const Vec2 q = joint_angles_at(tr, entry.result.passage_times[k]);
    const Vec2 elbow{in.robot.l1 * std::cos(q[0]), in.robot.l1 * std::sin(q[0])};
    const Vec2 tip = model.forward_kinematics(q);
    whole.add(elbow);
    whole.add(tip);
    s << "0 0\n" << num(elbow[0]) << ' ' << num(elbow[1]) << '\n' << num(tip[0]) << ' ' << num(tip[1]) << "\n\n";
  }
  s << "EOD\n$path << EOD\n";
  for (std::size_t i : plot_indices(tr.size())) {
    const Vec2 p = model.forward_kinematics({tr.q1[i], tr.q2[i]});
    whole.add(p);
    zoom.add(p);
    s << num(p[0]) << ' ' << num(p[1]) << '\n';
  }
  s << "EOD\n$wp << EOD\n";
  for (const auto& w : in.waypoints) {
    whole.add(w.p);
    zoom.add(w.p);
    s << num(w.p[0]) << ' ' << num(w.p[1]) << ' ' << w.id << '\n';
  }
  for (const Vec2& p : {in.start, in.goal}) {
    whole.add(p);
    zoom.add(p);
  }
  s << "EOD\n$ends << EOD\n"
    << num(in.start[0]) << ' ' << num(in.start[1]) << " start\n"
    << num(in.goal[0]) << ' ' << num(in.goal[1]) << " goal\nEOD\n";

  auto ranges = [&s](const Bounds& b, double frac) {
    const double pad = frac * std::max({b.x1 - b.x0, b.y1 - b.y0, 0.05});
    s << "set xrange [" << num(b.x0 - pad) << ":" << num(b.x1 + pad) << "]\n"
      << "set yrange [" << num(b.y0 - pad) << ":" << num(b.y1 + pad) << "]\n";
  };
  const std::string arms = "$arms using 1:2 with linespoints lc rgb \"#a9b8cc\" lw 1 pt 7 ps 0.4",
                    path = "$path using 1:2 with lines lc rgb \"#1f5fbf\" lw 2",
                    wp = "$wp using 1:2 with points pt 7 ps 0.8 lc rgb \"#d62728\"",
                    start = "$ends every ::0::0 using 1:2 with points pt 5 ps 1.3 lc rgb \"#2ca02c\"",
                    goal = "$ends every ::1::1 using 1:2 with points pt 9 ps 1.6 lc rgb \"#9467bd\"";
  s << "set multiplot layout 1,2 title " << gnuplot_quote(entry_caption(inst, entry)) << "\n"
    << "set size ratio -1\nset xlabel \"x [m]\"\nset ylabel \"y [m]\"\nset grid lc rgb \"#e6e6e6\"\n";
  // left: the whole arm
  s << "set title \"the arm at the passage times\"\nset key below horizontal maxrows 2 samplen 2 height 1\n";
  ranges(whole, 0.05);
  s << "plot " << arms << " title \"arm at the passage times\", \\\n     " << path
    << " title \"end-effector path\", \\\n     " << wp << " title \"waypoints\", \\\n     " << start
    << " title \"start\", \\\n     " << goal << " title \"goal\", \\\n"
    << "     \"+\" using (0):(0) every ::0::0 with points pt 4 ps 1.5 lc rgb \"#000000\" title \"base\"\n";
  // right: the waypoints, numbered by id. Each label goes, of eight directions around its
  // point, to the one farthest from the path, the other points and the labels placed so
  // far, so that ids stay legible where waypoints crowd or lie on a line.
  s << "set title \"waypoints (ids) and end-effector path\"\nunset key\n";
  ranges(zoom, 0.08);
  {
    const double r = 0.035 * std::max({zoom.x1 - zoom.x0, zoom.y1 - zoom.y0, 0.05});
    std::vector<Vec2> obstacles{in.start, in.goal};
    for (const auto& w : in.waypoints) obstacles.push_back(w.p);
    const std::size_t stride = std::max<std::size_t>(1, tr.size() / 800);
    for (std::size_t i = 0; i < tr.size(); i += stride) obstacles.push_back(model.forward_kinematics({tr.q1[i], tr.q2[i]}));
    const std::size_t first_label = obstacles.size();
    for (const auto& w : in.waypoints) {
      Vec2 best_at = {w.p[0] + r, w.p[1] + r};
      double best_clearance = -1.0;
      for (int k = 0; k < 8; ++k) {
        const double a = kPi / 4.0 * k + kPi / 8.0;
        const Vec2 at{w.p[0] + r * std::cos(a), w.p[1] + 0.8 * r * std::sin(a)};
        double clearance = INFINITY;
        for (std::size_t i = 0; i < obstacles.size(); ++i) {
          // a label placed earlier is wider than a point or a line: keep farther from it
          const double weight = i >= first_label ? 0.6 : 1.0;
          clearance = std::min(clearance, weight * std::hypot(at[0] - obstacles[i][0], at[1] - obstacles[i][1]));
        }
        if (clearance > best_clearance + 1e-12) {
          best_clearance = clearance;
          best_at = at;
        }
      }
      obstacles.push_back(best_at);
      s << "set label " << gnuplot_quote(std::to_string(w.id)) << " at " << num(best_at[0]) << "," << num(best_at[1])
        << " center font \",10\" tc rgb \"#7a1010\" front\n";
    }
  }
  s << "plot " << arms << ", \\\n     " << path << ", \\\n     " << wp << ", \\\n     "
    << start << ", \\\n     " << goal << ", \\\n"
    << "     $ends using 1:2:3 with labels offset char 0,-1.1 font \",10\"\n"
    << "unset label\nunset multiplot\n";
  return s.str();
}

std::string motion_script(const InstanceReport& inst, const ReportEntry& entry, const std::string& svg_file) {
  const SampledTrajectory& tr = entry.result.trajectory;
  std::ostringstream s;
  s << svg_terminal(760, 640, svg_file);
  s << "$m << EOD\n";
  for (std::size_t i : plot_indices(tr.size()))
    s << num(tr.t[i]) << ' ' << num(tr.dq1[i]) << ' ' << num(tr.dq2[i]) << ' ' << num(tr.tau1[i]) << ' '
      << num(tr.tau2[i]) << '\n';
  s << "EOD\n";
  const double t_end = tr.size() ? tr.t.back() : entry.result.instance.t_final;
  s << "set xrange [0:" << num(t_end) << "]\n"
    << "set grid lc rgb \"#e0e0e0\"\n"
    << "set key outside right top vertical\n"
    << "set lmargin 10\nset rmargin 14\n";
  const std::size_t visits = std::min(entry.result.order.size(), entry.result.passage_times.size());
  for (std::size_t k = 0; k < visits; ++k)
    s << "set arrow from " << num(entry.result.passage_times[k]) << ", graph 0 to "
      << num(entry.result.passage_times[k]) << ", graph 1 nohead lc rgb \"#b0b0b0\" dt 2 back\n";
  s << "set multiplot layout 2,1 title " << gnuplot_quote(entry_caption(inst, entry)) << "\n";
  // waypoint ids above the upper panel, alternating in height so that close ones stay legible
  for (std::size_t k = 0; k < visits; ++k)
    s << "set label " << gnuplot_quote(std::to_string(entry.result.order[k])) << " at first "
      << num(entry.result.passage_times[k]) << ", graph " << (k % 2 ? "1.09" : "1.03")
      << " center font \",9\" tc rgb \"#555555\"\n";
  s << "set ylabel \"joint velocity [rad/s]\"\nset format x \"\"\nset tmargin 3\nset bmargin 1\n"
    << "plot $m using 1:2 with lines lw 1.6 lc rgb \"#1f77b4\" title \"dq1\", \\\n"
       "     $m using 1:3 with lines lw 1.6 lc rgb \"#d62728\" title \"dq2\"\n"
    << "unset label\nset format x \"%g\"\nset tmargin 1\nset bmargin 3.5\n"
    << "set xlabel \"t [s] (dashed: passage times)\"\nset ylabel \"joint torque [N m]\"\n"
    << "plot $m using 1:4 with lines lw 1.6 lc rgb \"#1f77b4\" title \"τ1\", \\\n"
       "     $m using 1:5 with lines lw 1.6 lc rgb \"#d62728\" title \"τ2\"\n"
    << "unset multiplot\n";
  return s.str();
}

std::string profile_script(const std::vector<ProfileCurve>& curves, const std::string& title,
                           const std::string& xlabel, bool log_tau, const std::string& svg_file) {
  double largest = 1.0;
  for (const auto& c : curves)
    for (double r : c.ratios) largest = std::max(largest, r);
  const double tau_max = log_tau ? std::max(2.0, largest * 1.5) : std::max(1.05, 1.0 + 1.1 * (largest - 1.0));
  std::ostringstream s;
  s << svg_terminal(720, 440, svg_file);
  s << "set title " << gnuplot_quote(title) << "\n"
    << "set xlabel " << gnuplot_quote(xlabel) << "\nset ylabel \"fraction of instances with ratio ≤ τ\"\n"
    << "set grid lc rgb \"#e0e0e0\"\nset key below Left reverse samplen 3 height 1\n"
    << "set xrange [1:" << num(tau_max) << "]\nset yrange [0:1.05]\n"
    << (log_tau ? "set logscale x\n" : "");
  std::string plot = "plot ";
  for (std::size_t k = 0; k < curves.size(); ++k) {
    const ProfileCurve& c = curves[k];
    s << "$c" << k << " << EOD\n";
    s << "1 " << num(profile_fraction(c, 1.0)) << '\n';
    for (std::size_t i = 0; i < c.ratios.size(); ++i) {
      if (c.ratios[i] <= 1.0 || (i + 1 < c.ratios.size() && c.ratios[i + 1] == c.ratios[i])) continue;
      s << num(c.ratios[i]) << ' ' << num(profile_fraction(c, c.ratios[i])) << '\n';
    }
    s << num(tau_max) << ' ' << num(profile_fraction(c, tau_max)) << "\nEOD\n";
    plot += (k ? ", \\\n     " : "") + std::string("$c") + std::to_string(k) + " using 1:2 with steps lw " +
            (k % 2 ? "2" : "2.5") + " dt " + std::to_string(1 + k % 4) + " lc rgb \"" +
            kColors[k % (sizeof kColors / sizeof *kColors)] + "\" title " + gnuplot_quote(c.label);
  }
  if (curves.empty()) plot += "NaN notitle";
  s << plot << '\n';
  return s.str();
}

std::string inline_svg(const std::string& svg, const std::string& id_prefix, const std::string& title) {
  std::string s = svg.substr(std::min(svg.find("<svg"), svg.size()));
  auto replace_all = [&s](const std::string& from, const std::string& to) {
    for (std::size_t pos = s.find(from); pos != std::string::npos; pos = s.find(from, pos + to.size()))
      s.replace(pos, from.size(), to);
  };
  replace_all("id='", "id='" + id_prefix);
  replace_all("id=\"", "id=\"" + id_prefix);
  replace_all("href='#", "href='#" + id_prefix);
  replace_all("href=\"#", "href=\"#" + id_prefix);
  replace_all("url(#", "url(#" + id_prefix);
  std::string escaped;
  for (char c : title) {
    if (c == '<') escaped += "&lt;";
    else if (c == '>') escaped += "&gt;";
    else if (c == '&') escaped += "&amp;";
    else escaped += c;
  }
  const std::size_t t = s.find("<title>Gnuplot</title>");
  if (t != std::string::npos) s.replace(t, std::strlen("<title>Gnuplot</title>"), "<title>" + escaped + "</title>");
  return s;
}

std::string html_figure(const Figure& f, const std::string& cls, const std::string& caption) {
  if (!f.drawn()) return "<p class=\"nofig\">" + html_escape(f.note) + "</p>\n";
  return "<figure class=\"" + cls + "\" id=\"" + f.name + "\">\n" + inline_svg(f.svg, f.name + "-", caption) +
         "\n<figcaption>" + html_escape(caption) + "</figcaption>\n</figure>\n";
}

std::string md_figure(const Figure& f, const std::string& caption) {
  if (!f.drawn()) return "*" + md_escape(f.note) + "*\n\n";
  return "![" + md_escape(caption) + "](" + f.file + ")\n\n";
}

}  // namespace multigoal
