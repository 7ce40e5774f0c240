#include "cli/run_setup.hpp"

#include "analysis/simulation.hpp"
#include "io/model_io.hpp"
#include "partition/partition.hpp"

#include <cstdio>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace skymbd::cli {

void releaseFreeMemory() {
#if defined(__GLIBC__)
  malloc_trim(0);
#endif
}

Model readModelFor(const std::string& path) {
  Model m = io::readModelFile(path);
  releaseFreeMemory();  // the reader's tree
  return m;
}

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
  releaseFreeMemory();  // the ordering's and the analysis' working arrays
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
  if (a.projection) m.settings.projection = *a.projection;
  checkRunSettings(m.settings);
  m.validate();
}

}  // namespace skymbd::cli
