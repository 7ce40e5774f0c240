#include "cli/run_setup.hpp"

#include "integrate/integrator.hpp"
#include "partition/partition.hpp"

#include <cstdio>
#include <stdexcept>

namespace skymbd::cli {

std::string describeSolverPartition(const Model& model, const PartitionedSolver& p, std::optional<int> partition) {
  char head[160];
  std::snprintf(head, sizeof head, "partition (%s, %d thread%s):\n",
                partition ? "automatic, METIS" : model.subsystems.empty() ? "automatic, METIS, K = 2" : "from the model",
                p.threads(), p.threads() == 1 ? "" : "s");
  return head + describePartition(model, p.partition());
}

std::unique_ptr<LinearSolver> makeSolver(System& sys, const Settings& s, std::optional<int> partition,
                                         std::optional<int> threads, bool print) {
  SolverOptions o;
  o.ordering = s.ordering;
  o.partition = partition.value_or(0);
  o.threads = threads.value_or(0);
  auto solver = makeLinearSolver(s.solver, sys.model(), o);
  if (const auto* p = dynamic_cast<const PartitionedSolver*>(solver.get())) {
    sys.setThreads(p->threads(), p->partition().body_subsystem);
    if (print) std::printf("%s", describeSolverPartition(sys.model(), *p, partition).c_str());
  }
  solver->analyze(sys);
  return solver;
}

void applyOverrides(Model& m, const RunArgs& a) {
  if (a.solver) m.settings.solver = *a.solver;
  if (a.ordering) m.settings.ordering = *a.ordering;
  if (a.t_end) m.settings.t_end = *a.t_end;
  if (a.report_step) m.settings.report_step = *a.report_step;
  if (a.tol) m.settings.tol = *a.tol;
  if (a.nr_tol) m.settings.nr_tol = *a.nr_tol;
  if (a.max_steps) m.settings.max_steps = *a.max_steps;
  if (a.integrator) m.settings.integrator = *a.integrator;
  if (a.error_norm) m.settings.error_norm = *a.error_norm;
  if (a.rtol) m.settings.rtol = *a.rtol;
  if (a.atol) m.settings.atol = *a.atol;
  if (a.fixed_step) m.settings.fixed_step = *a.fixed_step;
  const Settings& s = m.settings;
  if (needsFixedStep(s.integrator) && !(s.fixed_step > 0.0))
    throw std::invalid_argument("integrator " + s.integrator +
                                " has no error estimate: it needs a fixed step (--fixed-step H, or the model's "
                                "simulation: fixed_step)");
  if (refusesFixedStep(s.integrator) && s.fixed_step > 0.0)
    throw std::invalid_argument("integrator " + s.integrator +
                                " takes no fixed step (it is a multistep method): use rkf45, dopri5, bs32, rk4 or "
                                "genalpha with --fixed-step");
  if (s.fixed_step > s.t_end) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "the fixed step %g s is longer than the run (t_end %g s)", s.fixed_step, s.t_end);
    throw std::invalid_argument(buf);
  }
  if (s.t_end / s.report_step > Settings::kMaxReports) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "t_end %g s / report_step %g s makes %.3g report times, more than 1e7: "
                  "raise --report-step or lower --t-end",
                  s.t_end, s.report_step, s.t_end / s.report_step);
    throw std::invalid_argument(buf);
  }
  m.validate();
}

}  // namespace skymbd::cli
