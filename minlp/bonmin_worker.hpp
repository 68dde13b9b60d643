#pragma once
// Bonmin in a worker process: the child side of run_bonmin. It runs Bonmin's search on
// the MINLP (bonmin_minlp.hpp), sends incumbents and progress to the parent as notes on
// `note_fd` while it runs, stops itself at the deadline and replies with what Bonmin
// returned. Only this file and bonmin_minlp talk to Bonmin.

#include <nlohmann/json.hpp>

#include "base/run_control.hpp"
#include "minlp/bonmin_options.hpp"
#include "model/instance.hpp"

namespace multigoal {

// The reply: Bonmin's status, MIP status, objective, bound, counts, the options it was
// given and its best order, or the error that ended it.
nlohmann::json run_bonmin_in_worker(const Instance& instance, const BonminOptions& options, double began,
                                    double deadline, int note_fd, const StopToken& stop);

// Bonmin reports "no value" as a huge number (1e100 and above), not as an infinity: such a
// value, and any non-finite one, as null.
nlohmann::json bonmin_value_or_null(double v);

}  // namespace multigoal
