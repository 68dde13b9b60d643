// The numbers of the report: results read, verified, grouped per (instance, label);
// best known energies, gaps, wins, time means, virtual best, paper comparisons and the
// performance profiles. No output here (report_write.cpp) and no plotting
// (report_figures.cpp).

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <system_error>

#include "base/file_write.hpp"
#include "reports/report.hpp"
#include "reports/report_common.hpp"
#include "solve/tree_search_report.hpp"

namespace multigoal {

namespace fs = std::filesystem;

namespace {

constexpr double kWinTolerance = 1e-6;   // relative, for wins and ties to the best
constexpr double kTimeShift = 1.0;       // [s], shifted geometric mean
constexpr double kTimeFloor = 1e-3;      // [s], time ratios use max(t, this)

// Which of several files of one (instance, label) the report keeps; lower is better:
// verified before merely solved before failed, then as a search picks its best (an
// accurate energy before an inaccurate one, then the lower), so that whenever any file of
// the pair holds the instance's best known energy (kGapRule) the kept one does.
bool better(const ResultRow* a, const ResultRow* b) {
  auto rank = [](const ResultRow& x) { return x.verified ? 0 : x.solved ? 1 : 2; };
  if (rank(*a) != rank(*b)) return rank(*a) < rank(*b);
  return a->solved && b->solved &&
         ranks_before(a->result.status, a->result.energy, b->result.status, b->result.energy);
}

std::optional<double> shifted_geometric_mean(const std::vector<double>& times) {
  if (times.empty()) return std::nullopt;
  double sum = 0.0;
  for (double t : times) sum += std::log(std::max(t, 0.0) + kTimeShift);
  return std::exp(sum / times.size()) - kTimeShift;
}

PaperEnergy paper_energy(const InstanceReport& inst, const std::string& label) {
  PaperEnergy pe;
  pe.status = "not run";
  for (const auto& e : inst.entries) {
    if (e.label != label || !e.present) continue;
    pe.run = true;
    pe.solved = e.solved;
    pe.verified = e.verified;
    pe.energy = e.result.energy;
    pe.status = to_string(e.result.status);
  }
  return pe;
}

// The paper's two stated comparisons of its orders (its section 4).
void add_claims(ReportData& data) {
  struct Claim {
    const char* instance;
    const char* statement;
    const char* formula;
    const char* paper_value;
    bool bonmin_better;  // true: (E_ms - E_bonmin) / E_ms = value; false: (E_bonmin - E_ms) / E_bonmin > value
    double value;        // [%]
  };
  static const Claim kClaims[] = {
      {"LIN-18B", "Bonmin's order is 2.29% below the multi-start order",
       "(E_multistart - E_bonmin) / E_multistart", "2.29%", true, 2.29},
      {"LAT-12", "the multi-start order is over 5% below Bonmin's", "(E_bonmin - E_multistart) / E_bonmin",
       "> 5%", false, 5.0},
  };
  for (const Claim& c : kClaims) {
    PaperClaim pc;
    pc.instance = c.instance;
    pc.paper_statement = c.statement;
    pc.formula = c.formula;
    pc.paper_value = c.paper_value;
    const PaperRow* row = nullptr;
    for (const auto& r : data.paper)
      if (r.instance == c.instance) row = &r;
    if (!row) {
      pc.verdict = "instance not in these results";
    } else if (!row->multistart.solved || !row->bonmin.solved) {
      pc.verdict = std::string("cannot measure: paper multi-start order ") + row->multistart.status +
                   ", paper Bonmin order " + row->bonmin.status;
    } else {
      const double ems = row->multistart.energy, ebon = row->bonmin.energy;
      const double measured = c.bonmin_better ? 100.0 * (ems - ebon) / ems : 100.0 * (ebon - ems) / ebon;
      pc.measured_percent = measured;
      if (c.bonmin_better) {
        if (measured <= 0.0)
          pc.verdict = "does not hold: under our model Bonmin's order is not below the multi-start order";
        else if (std::fabs(measured - c.value) <= 0.1)
          pc.verdict = "agrees (within 0.1 percentage points)";
        else
          pc.verdict = "same direction (Bonmin's order lower); " +
                       format_number("%+.2f", measured - c.value) + " percentage points from the paper";
      } else {
        pc.verdict = measured > c.value ? "holds" : "does not hold";
      }
      if (!row->multistart.verified || !row->bonmin.verified) pc.verdict += " (a result did not pass verify)";
    }
    data.claims.push_back(std::move(pc));
  }
}

}  // namespace

std::vector<std::string> expand_report_inputs(const std::vector<std::string>& inputs) {
  if (inputs.empty()) throw InputError("report: no result files or folders given");
  std::vector<std::string> files;
  for (const auto& input : inputs) {
    std::error_code ec;
    if (!fs::is_directory(input, ec)) {
      // A typo in a path is an error, not an empty report; a file that is there but is
      // not a result is skipped and listed, as in a folder.
      check_input_file(input, "result file");
      files.push_back(input);
      continue;
    }
    std::vector<std::string> inside;
    for (fs::directory_iterator it(input, ec), end; !ec && it != end; it.increment(ec)) {
      std::error_code fec;
      if (it->path().extension() == ".json" && it->is_regular_file(fec)) inside.push_back(it->path().string());
    }
    if (ec) throw InputError("report: cannot list folder '" + input + "': " + ec.message());
    std::sort(inside.begin(), inside.end());
    files.insert(files.end(), inside.begin(), inside.end());
  }
  if (files.empty()) throw InputError("report: no *.json result files in the given folders");
  return files;
}

double profile_fraction(const ProfileCurve& curve, double tau) {
  if (curve.instances <= 0) return 0.0;
  const auto n = std::upper_bound(curve.ratios.begin(), curve.ratios.end(), tau) - curve.ratios.begin();
  return static_cast<double>(n) / curve.instances;
}

ReportData build_report_data(const std::vector<std::string>& files, const VerifyOptions& verify) {
  ReportData data;
  data.files = static_cast<int>(files.size());

  ResultsTable table = load_results_table(files, verify);
  data.results = static_cast<int>(table.rows.size());
  data.skipped = table.skipped;
  data.notes = table.notes;

  // instance -> label -> rows of that pair, in input order
  std::map<std::string, std::map<std::string, std::vector<ResultRow*>>> groups;
  std::map<std::string, Instance> first_instance;
  std::map<std::string, std::string> first_file;
  std::set<std::string> labels;
  for (auto& row : table.rows) {
    const std::string name = row.result.instance.name;
    auto [it, fresh] = first_instance.try_emplace(name, row.result.instance);
    if (fresh) {
      first_file[name] = row.file;
    } else if (instance_to_json(it->second) != instance_to_json(row.result.instance)) {
      data.notes.push_back("instance " + name + ": " + row.file + " embeds other reference orders than " +
                           first_file[name] + " (the report uses the latter's)");
    }
    const std::string label = label_of(row.result);
    labels.insert(label);
    groups[name][label].push_back(&row);
  }
  data.labels.assign(labels.begin(), labels.end());

  for (auto& [name, by_label] : groups) {
    InstanceReport inst;
    inst.name = name;
    inst.instance = first_instance[name];
    for (const auto& label : data.labels) {
      ReportEntry e;
      e.instance = name;
      e.label = label;
      auto found = by_label.find(label);
      if (found == by_label.end()) {
        e.verify_note = "no result";
        data.notes.push_back(name + ": no result for method '" + label + "' (missing)");
        inst.entries.push_back(std::move(e));
        continue;
      }
      const auto& list = found->second;
      ResultRow* const best = *std::min_element(list.begin(), list.end(), better);
      if (list.size() > 1) {
        std::string others;
        for (const ResultRow* row : list)
          if (row != best) others += (others.empty() ? "" : ", ") + row->file;
        data.notes.push_back(name + " / " + label + ": " + std::to_string(list.size()) +
                             " result files; kept the best energy, " + best->file + " (dropped: " + others + ")");
      }
      static_cast<ResultRow&>(e) = std::move(*best);
      e.present = true;
      e.files = static_cast<int>(list.size());
      if (const auto* tree = report_as<TreeSearchReport>(e.result); tree && tree->nodes)
        e.nodes = static_cast<double>(*tree->nodes);
      if (!e.solved)
        data.notes.push_back(name + " / " + label + ": " + e.verify_note + ", " + e.file);
      else if (!e.verified)
        data.notes.push_back(name + " / " + label + ": " + e.verify_note + " (" + e.file + ")");
      inst.entries.push_back(std::move(e));
    }
    const auto best_known = table.best_energy.find(name);
    if (best_known != table.best_energy.end()) {
      const double best = best_known->second;
      inst.best_energy = best;
      // the entry that holds it: one does, as the kept file of each pair ranks accurate first
      for (int i = 0; i < static_cast<int>(inst.entries.size()) && inst.best_entry < 0; ++i) {
        const auto& e = inst.entries[i];
        if (e.verified && is_accurate(e.result.status) && e.result.energy == best) inst.best_entry = i;
      }
      // Only a result that could be the best known reaches it: an inaccurate energy below
      // it neither wins nor becomes the virtual best, whose energy the report calls the
      // best known.
      auto reaches_best = [best](const ReportEntry& e) {
        return e.verified && is_accurate(e.result.status) && e.result.energy <= best + kWinTolerance * std::fabs(best);
      };
      for (const auto& e : inst.entries)
        if (reaches_best(e)) inst.winners.push_back(e.label);
      // Among ties, the virtual best is a method that chose its order itself rather than
      // one handed a reference order, so that "our best order" is one we found.
      for (int i = 0; i < static_cast<int>(inst.entries.size()); ++i) {
        const auto& e = inst.entries[i];
        if (reaches_best(e) && e.result.order_source.empty()) {
          inst.best_entry = i;
          break;
        }
      }
      inst.figure_entry = inst.best_entry;
    } else {
      data.notes.push_back(name + ": no result with a verified solution, so no best known energy and no gaps");
      for (int i = 0; i < static_cast<int>(inst.entries.size()); ++i) {
        const auto& e = inst.entries[i];
        if (e.solved && (inst.figure_entry < 0 || e.result.energy < inst.entries[inst.figure_entry].result.energy))
          inst.figure_entry = i;
      }
    }
    data.instances.push_back(std::move(inst));
  }

  // per-method summary
  const std::size_t n_labels = data.labels.size();
  for (std::size_t k = 0; k < n_labels; ++k) {
    MethodSummary m;
    m.label = data.labels[k];
    std::vector<double> times;
    for (const auto& inst : data.instances) {
      const ReportEntry& e = inst.entries[k];
      if (!e.present) continue;
      ++m.results;
      m.solved += e.solved;
      m.verified += e.verified;
      if (std::find(inst.winners.begin(), inst.winners.end(), e.label) != inst.winners.end()) ++m.wins;
      if (std::isfinite(e.result.wall_time_s)) times.push_back(e.result.wall_time_s);
    }
    m.sgm_time_s = shifted_geometric_mean(times);
    data.methods.push_back(std::move(m));
  }
  {
    MethodSummary& vb = data.virtual_best;
    vb.label = "virtual best";
    std::vector<double> times;
    for (const auto& inst : data.instances) {
      bool any = false, solved = false;
      for (const auto& e : inst.entries) {
        any = any || e.present;
        solved = solved || e.solved;
      }
      vb.results += any;
      vb.solved += solved;
      if (inst.best_entry < 0) continue;
      ++vb.verified;
      ++vb.wins;
      const double t = inst.entries[inst.best_entry].result.wall_time_s;
      if (std::isfinite(t)) times.push_back(t);
    }
    vb.sgm_time_s = shifted_geometric_mean(times);
  }

  // performance profiles: a missing, failed or unverified result never reaches
  for (std::size_t k = 0; k < n_labels; ++k) {
    ProfileCurve energy{data.labels[k], {}, static_cast<int>(data.instances.size())};
    ProfileCurve time = energy;
    for (const auto& inst : data.instances) {
      const ReportEntry& e = inst.entries[k];
      if (!e.verified || !inst.best_energy) continue;
      energy.ratios.push_back(std::max(1.0, e.result.energy / *inst.best_energy));
      double t_min = INFINITY;
      for (const auto& o : inst.entries)
        if (o.verified) t_min = std::min(t_min, std::max(o.result.wall_time_s, kTimeFloor));
      time.ratios.push_back(std::max(1.0, std::max(e.result.wall_time_s, kTimeFloor) / t_min));
    }
    std::sort(energy.ratios.begin(), energy.ratios.end());
    std::sort(time.ratios.begin(), time.ratios.end());
    data.energy_profile.push_back(std::move(energy));
    data.time_profile.push_back(std::move(time));
  }

  // paper reproduction
  for (const auto& inst : data.instances) {
    const auto& refs = inst.instance.reference_orders;
    const auto ms = refs.find("paper-multistart"), bon = refs.find("paper-bonmin");
    if (ms == refs.end() && bon == refs.end()) continue;
    PaperRow row;
    row.instance = inst.name;
    if (ms != refs.end()) row.paper_multistart = ms->second;
    if (bon != refs.end()) row.paper_bonmin = bon->second;
    if (inst.best_entry >= 0) {
      const ReportEntry& b = inst.entries[inst.best_entry];
      row.best_order = b.result.order;
      row.best_label = b.label;
      row.best_energy = b.result.energy;
      row.matches_multistart = !row.paper_multistart.empty() && row.best_order == row.paper_multistart;
      row.matches_bonmin = !row.paper_bonmin.empty() && row.best_order == row.paper_bonmin;
    }
    row.multistart = paper_energy(inst, "fixed-order reference:paper-multistart");
    row.bonmin = paper_energy(inst, "fixed-order reference:paper-bonmin");
    data.paper.push_back(std::move(row));
  }
  add_claims(data);

  std::vector<std::string> notes;
  for (const auto& s : data.skipped) notes.push_back("skipped: " + s);
  notes.insert(notes.end(), data.notes.begin(), data.notes.end());
  data.notes = std::move(notes);
  return data;
}

}  // namespace multigoal
