// skymbd command line: run, check, statics, matrix, pattern, plot, animate, gen, bench, sweep.
// Exit codes: 0 success, 1 usage error, 2 bad model file or option value, 3 the analysis failed,
// 130 / 143 stopped by SIGINT / SIGTERM.
#include "analysis/reactions.hpp"
#include "analysis/redundancy.hpp"
#include "analysis/simulation.hpp"
#include "integrate/integrator.hpp"
#include "analysis/statics.hpp"
#include "cli/animate.hpp"
#include "cli/options.hpp"
#include "cli/pattern.hpp"
#include "cli/run_setup.hpp"
#include "cli/progress.hpp"
#include "cli/sweep.hpp"
#include "io/ladder.hpp"
#include "io/model_io.hpp"
#include "partition/partition.hpp"
#include "solvers/partitioned.hpp"
#include "linalg/ordering.hpp"
#include "model/text.hpp"
#include "output/csv_writer.hpp"
#include "output/result_writer.hpp"
#include "output/matrix_market.hpp"

#include <algorithm>
#include <chrono>
#include <memory>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <new>
#include <sys/resource.h>
#include <optional>

#include <unistd.h>

namespace {

using namespace skymbd;

using cli::applyOverrides;
using cli::kExitBadInput;
using cli::makeSolver;
using cli::kExitFailed;
using cli::oneLine;
using cli::RunArgs;

// the signal that asked a run to stop (SIGINT, SIGTERM), 0 while none has
volatile std::sig_atomic_t g_signal = 0;

void printError(const std::string& message) { std::fprintf(stderr, "skymbd: %s\n", oneLine(message).c_str()); }

// --partition and --threads belong to the partitioned solver
void checkPartitionOptions(const Settings& s, std::optional<int> partition, std::optional<int> threads) {
  if (s.solver != "partitioned" && (partition || threads))
    throw std::invalid_argument(std::string(partition ? "--partition" : "--threads") +
                                " applies to the partitioned solver only (add --solver partitioned)");
}

// Redundant constraints at the initial state: removed, each element named in a warning (as ADAMS
// does), or an error with --redundant error. 0 to go on, else the exit code (the message
// printed). A singular initial state throws AssemblyError (exit 3).
int handleRedundancy(System& sys, const std::string& path, const std::string& policy) {
  const RedundancyReport rep = removeRedundantConstraints(sys);
  if (!rep.singular.empty()) throw AssemblyError("initial conditions: " + rep.singular);
  if (rep.removed.empty()) return 0;
  const std::vector<std::string> lines = describeRedundancy(sys, rep, policy != "error");
  if (policy == "error") {
    std::string all;
    for (const std::string& l : lines) all += (all.empty() ? "" : "; ") + l;
    printError(path + ": redundant constraints (--redundant error; the default removes them): " + all);
    return kExitBadInput;
  }
  for (const std::string& l : lines) printError("warning: " + path + ": " + l);
  return 0;
}

// --bodies: the bodies' indices in model order (duplicates once); an unknown name is an error
// that names it, with the closest body's name
std::vector<int> selectBodies(const Model& m, const std::optional<std::string>& given) {
  std::vector<int> chosen;
  if (!given) return chosen;
  std::vector<std::string> names;
  for (std::size_t a = 0;;) {
    const std::size_t b = given->find(',', a);
    names.push_back(given->substr(a, b == std::string::npos ? std::string::npos : b - a));
    if (b == std::string::npos) break;
    a = b + 1;
  }
  std::vector<std::string> all;
  for (int b = 0; b < m.numBodies(); ++b) all.push_back(m.bodyName(b));
  for (const std::string& n : names) {
    if (n.empty()) throw std::invalid_argument("--bodies: an empty body name (two commas, or a comma at an end)");
    const int b = m.findBody(n);
    if (b < 0) {
      const std::vector<std::string> like = namesLike(n, all, 1);
      std::string hint;
      if (!like.empty()) {
        hint = " (did you mean '" + printable(like[0], 60, true) + "'?)";
      } else {
        for (std::size_t k = 0; k < all.size() && k < 6; ++k) hint += (k ? ", " : "") + printable(all[k], 60, true);
        hint = " (its bodies: " + hint + (all.size() > 6 ? ", ... " + std::to_string(all.size()) + " in all" : "") + ")";
      }
      throw std::invalid_argument("--bodies: no body '" + printable(n, 60, true) + "' in the model" + hint);
    }
    chosen.push_back(b);
  }
  std::sort(chosen.begin(), chosen.end());
  chosen.erase(std::unique(chosen.begin(), chosen.end()), chosen.end());
  return chosen;
}

// the Lagrange multipliers' column names: <element>.lambda<k>, k = 1.. the element's rows
std::vector<std::string> lambdaColumns(const System& sys) {
  std::vector<std::string> names;
  names.reserve(static_cast<std::size_t>(sys.nc()));
  for (int j = 0; j < sys.numJoints(); ++j)
    for (int k = 0; k < sys.jointRows(j); ++k) names.push_back(sys.jointName(j) + ".lambda" + std::to_string(k + 1));
  return names;
}

int cmdRun(const RunArgs& a) {
  Model model = cli::readModelFor(a.model);
  applyOverrides(model, a);
  checkPartitionOptions(model.settings, a.partition, a.threads);
  // options that would do nothing: said, not silently dropped
  const Settings& st = model.settings;
  if ((a.rtol || a.atol) && st.error_norm != "rms" && !isImplicit(st.integrator))
    printError("warning: " + a.model + ": --rtol and --atol apply to the rms norm (--error-norm rms); " + st.integrator +
               " with the paper norm uses --tol");
  if (a.error_norm && *a.error_norm == "paper" && isImplicit(st.integrator))
    printError("warning: " + a.model + ": integrator " + st.integrator +
               " controls its error in the rms norm (rtol, atol; --tol where they are not given), not the paper norm");
  if (st.projection == "violated" && st.nr_tol > st.tol && st.integrator != "bdf") {
    char nr[32];
    std::snprintf(nr, sizeof nr, "%g", st.nr_tol);
    printError("warning: " + a.model + ": with projection 'violated' |Phi| drifts up to nr_tol (" + nr +
               "), above the integration's tolerance; set --nr-tol as tight as the accuracy wanted");
  }
  cli::refuseOverwritingModel(a.model, a.out);
  const std::vector<int> bodies = selectBodies(model, a.bodies);
  if (!a.animate.empty() && !bodies.empty() && static_cast<int>(bodies.size()) < model.numBodies())
    throw std::invalid_argument("--animate draws every body: not with --bodies, which leaves some out (animate a run "
                                "without --bodies)");
  if (!a.animate.empty()) {  // said before the run, not after it
    cli::refuseOverwritingModel(a.model, a.animate);
    std::error_code ec;
    if (a.animate == a.out || std::filesystem::equivalent(a.animate, a.out, ec))
      throw std::invalid_argument(a.animate + ": --animate would overwrite the result file; give another name");
    // the page is made from the rows read back: -o must be a file (not /dev/stdout, a pipe)
    if (std::filesystem::exists(a.out, ec) && !std::filesystem::is_regular_file(a.out, ec))
      throw std::invalid_argument("--animate reads the result back: -o " + a.out + " must be a file, not a device or a pipe");
    const std::filesystem::path dir = std::filesystem::path(a.animate).parent_path();
    if (::access(dir.empty() ? "." : dir.c_str(), W_OK) != 0 || std::filesystem::is_directory(a.animate, ec))
      throw std::invalid_argument(a.animate + ": cannot write the animation there: " +
                                  (std::filesystem::is_directory(a.animate, ec) ? std::string("it is a directory")
                                                                                : std::string(std::strerror(errno))));
  }
  System sys(model);
  if (const int code = handleRedundancy(sys, a.model, a.redundant)) return code;
  auto solver = makeSolver(sys, model.settings, a.partition, a.threads, !a.quiet);
  SimulationOptions so = SimulationOptions::fromSettings(model.settings);
  so.track_energy = a.energy;
  so.interrupt = &g_signal;  // checked between steps too, not only at the reports
  // the progress line on a terminal (after a second; never in a pipe or a log)
  cli::ProgressLine progress(model.settings.t_end, !a.quiet && cli::ProgressLine::stderrIsTerminal());
  long steps_so_far = 0;
  so.progress = [&progress, &steps_so_far](double t, long steps) {
    steps_so_far = steps;
    progress.update(t, steps);
  };
  Simulation sim(sys, *solver, so);
  // extra columns: reactions and efforts, then the energy balance
  std::vector<std::string> extra_names;
  if (a.reactions) extra_names = reactionColumns(model);
  const std::size_t n_reactions = extra_names.size();
  if (a.energy)
    for (const char* c : {"energy.kinetic", "energy.potential", "energy.dissipated", "energy.input"}) extra_names.push_back(c);
  std::vector<double> extra(extra_names.size(), 0.0);
  // the result file: CSV, or HDF5 by its extension (with lambda; the removed rows' as NaN)
  output::ResultLayout layout;
  layout.bodies = bodies;
  layout.extra_columns = extra_names;
  layout.model_file = a.model;
  if (output::isHdf5Path(a.out)) {
    layout.lambda_columns = lambdaColumns(sys);
    layout.lambda_blank.assign(layout.lambda_columns.size(), false);
    for (const int r : sys.removedRows()) layout.lambda_blank[static_cast<std::size_t>(r)] = true;
  }
  std::unique_ptr<output::ResultWriter> result_file;
  try {
    result_file = output::openResultWriter(a.out, model, layout);
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(e.what());
  }
  output::ResultWriter& csv = *result_file;
  const int removed = static_cast<int>(sys.removedRows().size());
  if (a.reactions && removed > 0) {  // the reactions the removal leaves undetermined: empty cells
    std::vector<bool> blank = undeterminedReactions(sys);
    blank.resize(extra_names.size(), false);
    csv.setBlankColumns(blank);
  }
  long report = 0;  // report times seen; every a.every-th is written
  if (!a.quiet && sim.degreesOfFreedom() == 0 && sys.nc() > removed)
    std::printf("no degrees of freedom (%d coordinates, %d constraints): kinematic analysis at each report time\n",
                sys.nv(), sys.nc() - removed);
  std::string overflow;  // set when a state is not finite: the row is not written and the run stops
  double balance0 = 0.0, balance_drift = 0.0;  // kinetic + potential + dissipated - input (--energy)
  // SIGINT / SIGTERM: the run stops at the next report, its rows complete and flushed
  g_signal = 0;
  struct sigaction sa {};
  sa.sa_handler = [](int sig) { g_signal = sig; };
  sa.sa_flags = SA_RESETHAND | SA_RESTART;  // a second signal ends the process; writes are not cut short
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  double t_last = 0.0;
  SimulationResult r = sim.run([&](double t, const double* q, const double* qd, const double* qdd, const double* lambda) {
    if (g_signal) return false;
    t_last = t;
    overflow = nonFiniteState(model, t, q, qd, qdd);
    if (!overflow.empty()) return false;
    if (a.reactions) computeReactions(sys, sim.analyzer().evaluation(), q, lambda, extra.data());
    if (a.energy) {
      double* e = extra.data() + n_reactions;
      e[0] = sys.kineticEnergy(qd);
      e[1] = sys.potentialEnergy(t, q);
      e[2] = sim.dissipatedEnergy();
      e[3] = sim.inputEnergy();
      const double balance = e[0] + e[1] + e[2] - e[3];
      if (report == 0) balance0 = balance;
      balance_drift = std::max(balance_drift, std::abs(balance - balance0));
    }
    for (double v : extra)
      if (!std::isfinite(v)) {
        overflow = "a reaction or energy is not finite at t = " + std::to_string(t) + " s";
        return false;
      }
    if (report++ % a.every == 0) csv.row(t, q, qd, qdd, extra.data(), lambda);
    progress.update(t, steps_so_far);
    return true;
  });
  progress.clear();
  if (!overflow.empty()) {
    r.ok = false;
    r.error = overflow;
  }
  {  // the file ended: every row in it, and (HDF5) how the run ended
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.9g", t_last);
    const int sig = static_cast<int>(g_signal);
    csv.finish(sig ? "interrupted by signal " + std::to_string(sig) + " after t = " + buf + " s"
               : r.ok ? std::string("complete")
                      : "failed after t = " + std::string(buf) + " s: " + oneLine(r.error));
  }
  if (!a.quiet || !r.ok) {
    std::printf("model %s: %d bodies, %d joints, %d drivers, %d loads, nc = %d%s, solver %s (matrix %d x %d)\n",
                model.name.c_str(), sys.numBodies(), sys.numModelJoints(), sys.numJoints() - sys.numModelJoints(),
                static_cast<int>(model.dimension == 3 ? model.spatial.loads.size() : model.loads.size()), sys.nc(),
                removed ? (" (" + std::to_string(removed) + " removed as redundant)").c_str() : "", solver->name().c_str(),
                solver->matrixSize(), solver->matrixSize());
    std::printf("steps %ld accepted, %ld rejected, %ld failed, %ld evaluations; wall %.6f s\n", r.stats.steps,
                r.stats.rejected, r.stats.failed, r.stats.rhs_evals, r.wall_seconds);
    if (!r.kinematic && !r.integrator.empty()) {
      const Settings& st = model.settings;
      std::string how = r.integrator;
      IntegratorOptions tolerances;  // the rule the integrators apply to the settings
      tolerances.tol = st.tol;
      tolerances.rtol = st.rtol;
      tolerances.atol = st.atol;
      char b[200];
      if (st.fixed_step > 0.0)
        std::snprintf(b, sizeof b, ", fixed step %g s", st.fixed_step);
      else if (st.error_norm == "rms" || isImplicit(st.integrator))
        std::snprintf(b, sizeof b, ", rms norm rtol %g atol %g", tolerances.rmsRtol(), tolerances.rmsAtol());
      else
        std::snprintf(b, sizeof b, ", paper norm tol %g", st.tol);
      how += b;
      if (isImplicit(st.integrator)) {
        std::snprintf(b, sizeof b, ", %ld Newton matrices", r.stats.newton_setups);
        how += b;
      }
      const double simulated = r.stats.t_last;
      std::snprintf(b, sizeof b, "; real-time factor %.4g (%.6g s simulated / wall), worst step %.3g s, mean step %.3g s",
                    r.wall_seconds > 0 ? simulated / r.wall_seconds : 0.0, simulated, r.stats.step_seconds_max,
                    r.stats.steps > 0 ? r.stats.step_seconds_total / static_cast<double>(r.stats.steps) : 0.0);
      std::printf("integrator %s%s\n", how.c_str(), b);
    }
    // a failed run's figures may have overflowed: said in words, never printed as nan or inf
    const auto num = [](double x, const char* format) {
      if (!std::isfinite(x)) return std::string("(not finite)");
      char b[32];
      std::snprintf(b, sizeof b, format, x);
      return std::string(b);
    };
    std::printf("largest constraint residual %s (position), %s (velocity); energy change %s of %s%s\n",
                num(r.max_position_residual, "%.3e").c_str(), num(r.max_velocity_residual, "%.3e").c_str(),
                num(r.max_energy_change, "%.3e").c_str(), num(r.energy_initial, "%.6g").c_str(),
                sys.hasUncountedWork() ? " (not conserved: dampers, drivers, actuators or follower and time-varying loads do work)" : "");
    if (a.energy)
      std::printf("energy balance: kinetic + potential + dissipated - input = %s, drift %s\n", num(balance0, "%.6g").c_str(),
                  num(balance_drift, "%.3e").c_str());
    std::printf("wrote %d rows to %s\n", csv.rows(), a.out.c_str());
  }
  const int stopped_by = static_cast<int>(g_signal);  // read once: a signal after the run does not count
  signal(SIGINT, SIG_DFL);
  signal(SIGTERM, SIG_DFL);
  // the animation of the rows written, a failed or stopped run's too; its failure is said after
  // the run's own outcome, which keeps its exit code
  std::string animation_error;
  if (!a.animate.empty() && csv.rows() > 0) {
    cli::AnimateArgs an;
    an.model = a.model;
    an.csv = a.out;
    an.out = a.animate;
    try {
      cli::animateResult(model, an, a.quiet);
    } catch (const std::exception& e) {
      animation_error = e.what();
    }
  }
  const auto sayAnimation = [&animation_error] {
    if (!animation_error.empty()) printError(animation_error);
  };
  if (stopped_by) {
    char buf[120];
    std::snprintf(buf, sizeof buf, "interrupted (signal %d) after t = %.9g s: the rows up to then are in ", stopped_by,
                  t_last);
    printError(a.model + ": " + buf + a.out);
    sayAnimation();
    return 128 + stopped_by;
  }
  if (!r.ok) {
    printError(a.model + ": " + r.error);
    sayAnimation();
    return kExitFailed;
  }
  if (r.min_pivot_ratio < kPassedSingularPivotRatio) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "passed near a singular configuration at t = %.9g s (pivot ratio %.3g%s", r.min_pivot_t,
                  r.min_pivot_ratio, r.min_pivot_joint >= 0 ? ", at '" : "");
    printError("warning: " + a.model + ": " + buf + (r.min_pivot_joint >= 0 ? sys.jointName(r.min_pivot_joint) + "'" : "") +
               "): the results near it are only as accurate as that matrix allows");
  }
  sayAnimation();
  return animation_error.empty() ? 0 : kExitBadInput;
}

// static equilibrium from the model's initial position: one row with reactions and efforts
int cmdStatics(const std::string& path, const std::string& out, bool quiet, const std::string& redundant) {
  Model model = cli::readModelFor(path);
  System sys(model);
  cli::refuseOverwritingModel(path, out);
  if (const int code = handleRedundancy(sys, path, redundant)) return code;
  std::vector<double> q, qd, lambda;
  sys.initialState(q, qd);
  const StaticsResult r = solveStatics(sys, 0.0, q, lambda);
  if (!r.ok) {
    printError(path + ": " + r.error);
    return kExitFailed;
  }
  const std::vector<std::string> cols = reactionColumns(model);
  std::vector<double> extra(cols.size(), 0.0);
  Evaluation ev = sys.makeEvaluation();
  const std::vector<double> zero(static_cast<std::size_t>(sys.nv()), 0.0);  // velocities, accelerations
  sys.evaluate(0.0, q.data(), zero.data(), System::kJacobian, ev);
  computeReactions(sys, ev, q.data(), lambda.data(), extra.data());
  for (const std::vector<double>* v : {&q, &extra})
    for (double x : *v)
      if (!std::isfinite(x)) {
        printError(path + ": statics: the equilibrium or its reactions are not finite");
        return kExitFailed;
      }
  output::ResultLayout layout;  // CSV, or HDF5 by the extension (with lambda)
  layout.extra_columns = cols;
  layout.model_file = path;
  if (output::isHdf5Path(out)) {
    layout.lambda_columns = lambdaColumns(sys);
    layout.lambda_blank.assign(layout.lambda_columns.size(), false);
    for (const int row : sys.removedRows()) layout.lambda_blank[static_cast<std::size_t>(row)] = true;
  }
  std::unique_ptr<output::ResultWriter> csv;
  try {
    csv = output::openResultWriter(out, model, layout);
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(e.what());
  }
  if (!sys.removedRows().empty()) csv->setBlankColumns(undeterminedReactions(sys));
  csv->row(0.0, q.data(), zero.data(), zero.data(), extra.data(), lambda.data());
  csv->finish("complete");
  if (!quiet)
    std::printf("static equilibrium of %s after %d Newton iterations: |Phi_q^T lambda - Q| = %.3e, |Phi| = %.3e -> %s\n",
                model.name.c_str(), r.iterations, r.force_residual, r.constraint_residual, out.c_str());
  return 0;
}

int cmdMatrix(const std::string& path, const std::string& out, const std::string& order) {
  Model model = cli::readModelFor(path);
  cli::refuseOverwritingModel(path, out);
  const System sys(model);
  ProposedSolver solver(order);
  solver.analyze(sys);
  cli::assembleInitialMatrix(sys, solver);
  const auto& C = solver.matrix();
  try {
    output::writeMatrixMarket(out, C, "C = Phi_q M^-1 Phi_q^T of " + model.name + ", joint order " + order);
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(e.what());
  }
  std::printf("C: %d x %d, profile %zu, bandwidth %d, order %s -> %s\n", C.size(), C.size(), C.profile(),
              C.bandwidth(), order.c_str(), out.c_str());
  return 0;
}

/// This process's CPU time so far (user + system) [s] and its peak resident set size [MB]
/// (getrusage; 0 where unknown).
void processUsage(double& cpu_s, double& peak_mb) {
  struct rusage ru {};
  cpu_s = peak_mb = 0.0;
  if (getrusage(RUSAGE_SELF, &ru) != 0) return;
  cpu_s = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
          1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
  peak_mb = static_cast<double>(ru.ru_maxrss) / 1024.0;  // Linux: kilobytes
}

int cmdBench(const std::string& path, const std::string& solver_name, const std::string& order, long evals,
             std::optional<int> partition, std::optional<int> threads) {
  // the set-up's phases: wall and CPU time of each, and the peak memory after it (what a large
  // model costs before its first step: docs/performance.md, "Loading large models")
  using Clock = std::chrono::steady_clock;
  auto wall0 = Clock::now();
  double cpu0 = 0.0, peak = 0.0;
  processUsage(cpu0, peak);
  std::string phases;
  auto phase = [&](const char* name) {
    const auto wall = Clock::now();
    double cpu = 0.0;
    processUsage(cpu, peak);
    char buf[128];
    std::snprintf(buf, sizeof buf, "%s%s: %.3f s wall %.3f s cpu %.0f MB peak", phases.empty() ? "phases " : ", ",
                  name, std::chrono::duration<double>(wall - wall0).count(), cpu - cpu0, peak);
    phases += buf;
    wall0 = wall;
    cpu0 = cpu;
  };
  Model model = cli::readModelFor(path);
  model.settings.solver = solver_name;
  model.settings.ordering = order;
  checkPartitionOptions(model.settings, partition, threads);
  phase("load");
  // the System keeps the model: moved in, not copied (a million links: 380 MB once, not twice)
  System sys(std::move(model));
  const Model& m = sys.model();
  phase("system");
  auto solver = makeSolver(sys, m.settings, partition, threads, false);
  SimulationOptions so;
  Simulation sim(sys, *solver, so);
  std::vector<double> q, qd;
  sys.initialState(q, qd);
  phase("setup");
  sim.assemble(0.0, q, qd);
  Analyzer& an = sim.analyzer();
  // qdd and lambda into the analyzer's own buffers (nobody reads them here)
  if (!an.acceleration(0.0, q.data(), qd.data(), nullptr, nullptr).ok())
    throw std::runtime_error("acceleration analysis failed at the initial state");
  phase("first");
  const auto t0 = Clock::now();
  for (long k = 0; k < evals; ++k) an.acceleration(0.0, q.data(), qd.data(), nullptr, nullptr);
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  std::printf("model=%s solver=%s nq=%d nc=%d matrix=%d evals=%ld\n", m.name.c_str(), solver->name().c_str(),
              sys.nq(), sys.nc(), solver->matrixSize(), evals);
  std::printf("us_per_eval=%.6g\n", 1e6 * s / static_cast<double>(evals));
  std::printf("%s\n", phases.c_str());
  return 0;
}

int runCli(int argc, char** argv);

}  // namespace

int main(int argc, char** argv) {
  const int code = runCli(argc, argv);
  // what went to standard output must have arrived (a closed or full stdout is a failure: gen,
  // bench, --help and the summaries would otherwise exit 0 having written nothing)
  std::cout.flush();
  const bool lost = !std::cout || std::fflush(stdout) != 0 || std::ferror(stdout);
  if (lost && code == 0) {
    printError("cannot write to standard output");
    return kExitBadInput;
  }
  return code;
}

namespace {

int runCli(int argc, char** argv) {
  const cli::ParseOutcome p = cli::parseCommandLine(argc, argv);
  if (!p.parsed) {
    std::cout << p.out;  // --help, --help-all, --version
    if (!p.error.empty()) printError(p.error);
    return p.exit_code;
  }
  const cli::Options& o = p.options;
  try {
    switch (o.command) {
      case cli::Command::run: return cmdRun(o.run);
      case cli::Command::statics: return cmdStatics(o.statics.model, o.statics.out, o.statics.quiet, o.statics.redundant);
      case cli::Command::matrix: return cmdMatrix(o.matrix.model, o.matrix.out, o.matrix.order);
      case cli::Command::pattern: return cli::cmdPattern(o.pattern);
      case cli::Command::check: return cli::cmdCheck(o.check);
      case cli::Command::plot: return cli::cmdPlot(o.plot);
      case cli::Command::animate: return cli::cmdAnimate(o.animate);
      case cli::Command::gen: {
        const cli::GenArgs& g = o.gen;
        const Model m = g.kind == "chain"          ? io::makeChain(g.n)
                        : g.kind == "springchain"  ? io::makeSpringChain(g.n, g.stiffness, g.damping)
                        : g.kind == "chain6-split" ? io::makeChain6Split()
                        : g.kind == "ladder"       ? io::makeLadder(g.n, 3)
                        : g.kind == "spatial-chain" ? io::makeSpatialChain(g.n)
                                                   : io::makeFourbar();
        io::writeModelYaml(m, std::cout);
        return 0;
      }
      case cli::Command::bench: {
        const cli::BenchArgs& b = o.bench;
        return cmdBench(b.model, b.solver, b.order, b.evals, b.partition, b.threads);
      }
      case cli::Command::sweep: return cli::cmdSweep(o.sweep);
      case cli::Command::none: break;
    }
  } catch (const ModelError& e) {
    printError(e.what());
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    // a bad option value or output path for this model: said against the model file
    const std::string what = e.what(), model = o.modelPath();
    printError(model.empty() || what.rfind(model, 0) == 0 ? what : model + ": " + what);
    return kExitBadInput;
  } catch (const AssemblyError& e) {
    printError(o.modelPath() + ": " + e.what());
    return kExitFailed;
  } catch (const std::bad_alloc&) {
    printError("out of memory");
    return kExitFailed;
  } catch (const std::exception& e) {
    printError(e.what());
    return kExitFailed;
  }
  return 0;
}

}  // namespace
