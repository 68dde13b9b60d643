#include "minlp/assignment_state.hpp"

#include <string>

#include "model/instance.hpp"

namespace multigoal {

AssignmentState::AssignmentState(int num_waypoints) : n_(num_waypoints), cells_(num_waypoints * num_waypoints, Free) {
  if (num_waypoints < 1) throw InputError("AssignmentState: need at least one waypoint, got " + std::to_string(num_waypoints));
  feasible_ = propagate();  // one waypoint: its only visit is forced
}

AssignmentState AssignmentState::from_cells(int num_waypoints, const std::vector<signed char>& cells) {
  AssignmentState s(num_waypoints);
  if (static_cast<int>(cells.size()) != num_waypoints * num_waypoints)
    throw InputError("AssignmentState: expected " + std::to_string(num_waypoints * num_waypoints) + " cells, got " +
                     std::to_string(cells.size()));
  for (signed char c : cells)
    if (c != Free && c != One && c != Zero) throw InputError("AssignmentState: a cell is not free, one or zero");
  s.cells_ = cells;
  s.feasible_ = s.propagate();
  return s;
}

bool AssignmentState::fix(int visit, int waypoint, Cell value) {
  if (visit < 0 || visit >= n_ || waypoint < 0 || waypoint >= n_)
    throw InputError("AssignmentState::fix: index out of range");
  signed char& c = cells_[visit * n_ + waypoint];
  if (c != Free && c != value) feasible_ = false;
  c = value;
  if (feasible_) feasible_ = propagate();
  return feasible_;
}

bool AssignmentState::propagate() {
  bool changed = true;
  while (changed) {
    changed = false;
    // A one clears its row and column.
    for (int k = 0; k < n_; ++k)
      for (int j = 0; j < n_; ++j) {
        if (cell(k, j) != One) continue;
        for (int other = 0; other < n_; ++other) {
          if (other != j) {
            signed char& c = cells_[k * n_ + other];
            if (c == One) return false;
            if (c == Free) { c = Zero; changed = true; }
          }
          if (other != k) {
            signed char& c = cells_[other * n_ + j];
            if (c == One) return false;
            if (c == Free) { c = Zero; changed = true; }
          }
        }
      }
    // A row or column with a single candidate takes it; with none it is infeasible.
    for (int line = 0; line < n_; ++line)
      for (int by_row = 0; by_row < 2; ++by_row) {
        int candidates = 0, last = -1;
        bool has_one = false;
        for (int i = 0; i < n_; ++i) {
          const signed char c = by_row ? cell(line, i) : cell(i, line);
          if (c == One) has_one = true;
          if (c != Zero) { ++candidates; last = i; }
        }
        if (candidates == 0) return false;
        if (candidates == 1 && !has_one) {
          cells_[by_row ? line * n_ + last : last * n_ + line] = One;
          changed = true;
        }
      }
  }
  return true;
}

int AssignmentState::assigned(int visit) const {
  for (int j = 0; j < n_; ++j)
    if (cell(visit, j) == One) return j;
  return -1;
}

int AssignmentState::first_open_visit() const {
  for (int k = 0; k < n_; ++k)
    if (assigned(k) < 0) return k;
  return -1;
}

int AssignmentState::num_assigned() const {
  int count = 0;
  for (int k = 0; k < n_; ++k) count += assigned(k) >= 0;
  return count;
}

std::optional<std::vector<int>> AssignmentState::permutation() const {
  if (!feasible_) return std::nullopt;
  std::vector<int> order;
  for (int k = 0; k < n_; ++k) {
    const int j = assigned(k);
    if (j < 0) return std::nullopt;
    order.push_back(j);
  }
  return order;
}

std::vector<AssignmentFixing> AssignmentState::fixings() const {
  std::vector<AssignmentFixing> f;
  for (int k = 0; k < n_; ++k)
    for (int j = 0; j < n_; ++j)
      if (cell(k, j) != Free) f.push_back({k, j, cell(k, j) == One ? 1.0 : 0.0});
  return f;
}

}  // namespace multigoal
