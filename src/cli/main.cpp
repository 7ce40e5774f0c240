// skymbd command line: run, statics, matrix, pattern, gen, bench.
// Exit codes: 0 success, 1 usage error, 2 bad model file or option value, 3 the analysis failed,
// 130 / 143 stopped by SIGINT / SIGTERM.
#include "analysis/reactions.hpp"
#include "analysis/simulation.hpp"
#include "analysis/statics.hpp"
#include "cli/pattern.hpp"
#include "io/ladder.hpp"
#include "io/model_io.hpp"
#include "partition/partition.hpp"
#include "solvers/partitioned.hpp"
#include "linalg/ordering.hpp"
#include "model/text.hpp"
#include "output/csv_writer.hpp"
#include "output/matrix_market.hpp"

#include <CLI/CLI.hpp>

#include <charconv>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <new>
#include <optional>
#include <string_view>

namespace {

using namespace skymbd;

constexpr int kExitUsage = 1;
constexpr int kExitBadInput = 2;
constexpr int kExitFailed = 3;
// the signal that asked a run to stop (SIGINT, SIGTERM), 0 while none has
volatile std::sig_atomic_t g_signal = 0;
constexpr double kMaxReports = Settings::kMaxReports;

// one printable line: an error message never spans lines
std::string oneLine(const std::string& s) { return printable(s, std::string::npos, true); }

void printError(const std::string& message) { std::fprintf(stderr, "skymbd: %s\n", oneLine(message).c_str()); }

// the whole text as a double, or nothing
std::optional<double> parseDouble(const std::string& s) {
  double v = 0.0;
  const char* b = s.data();
  const char* e = s.data() + s.size();
  if (b != e && *b == '+') ++b;
  const auto r = std::from_chars(b, e, v);
  if (r.ec != std::errc() || r.ptr != e) return std::nullopt;
  return v;
}

// option checks, so that a bad value is reported against the option that carries it
CLI::Validator positiveFinite() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        const auto v = parseDouble(s);
        if (!v || !std::isfinite(*v) || !(*v > 0.0)) return "must be a positive number, got '" + s + "'";
        return {};
      },
      "POSITIVE", "positive");
}
CLI::Validator openUnit() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        const auto v = parseDouble(s);
        if (!v || !(*v > 0.0 && *v < 1.0)) return "must be a number between 0 and 1 (both excluded), got '" + s + "'";
        if (*v < Settings::kMinTol) {
          char buf[160];
          std::snprintf(buf, sizeof buf, "%s is below what double precision can reach: at least %.3g (100 epsilon)",
                        s.c_str(), Settings::kMinTol);
          return buf;
        }
        return {};
      },
      "IN (0,1)", "open_unit");
}
CLI::Validator positiveCount(long max) {
  return CLI::Validator(
      [max](std::string& s) -> std::string {
        long v = 0;
        const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
        if (r.ec != std::errc() || r.ptr != s.data() + s.size() || v < 1 || v > max)
          return "must be a whole number from 1 to " + std::to_string(max) + ", got '" + s + "'";
        s = std::to_string(v);  // decimal: CLI11 would read a leading 0 as octal ("010" = 8)
        return {};
      },
      max >= 1000000000L ? std::string("POSITIVE") : "1.." + std::to_string(max), "count");
}

struct RunArgs {
  std::string model, out;
  std::optional<std::string> solver, ordering;
  std::optional<double> t_end, report_step, tol, nr_tol;
  std::optional<long> max_steps;
  std::optional<int> partition, threads;
  bool quiet = false;
  bool reactions = false;
  bool energy = false;
};

// the solver the settings name; for partitioned, the partition is printed and the
// evaluation gets the same threads
std::unique_ptr<LinearSolver> makeSolver(System& sys, const Settings& s, std::optional<int> partition,
                                         std::optional<int> threads, bool print) {
  SolverOptions o;
  o.ordering = s.ordering;
  o.partition = partition.value_or(0);
  o.threads = threads.value_or(0);
  auto solver = makeLinearSolver(s.solver, sys.model(), o);
  if (const auto* p = dynamic_cast<const PartitionedSolver*>(solver.get())) {
    sys.setThreads(p->threads(), p->partition().body_subsystem);
    if (print)
      std::printf("partition (%s, %d thread%s):\n%s",
                  partition ? "automatic, METIS" : sys.model().subsystems.empty() ? "automatic, METIS, K = 2" : "from the model",
                  p->threads(), p->threads() == 1 ? "" : "s", describePartition(sys.model(), p->partition()).c_str());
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
  const Settings& s = m.settings;
  if (s.t_end / s.report_step > kMaxReports) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "t_end %g s / report_step %g s makes %.3g report times, more than 1e7: "
                  "raise --report-step or lower --t-end",
                  s.t_end, s.report_step, s.t_end / s.report_step);
    throw std::invalid_argument(buf);
  }
  m.validate();
}

// the first value of a state that is not finite, described; empty when all are finite
std::string nonFinite(const Model& m, const double* q, const double* qd, const double* qdd) {
  static const char* names[] = {"x", "y", "phi", "vx", "vy", "w", "ax", "ay", "alpha"};
  for (std::size_t b = 0; b < m.bodies.size(); ++b)
    for (int k = 0; k < 9; ++k) {
      const double* v = k < 3 ? q : k < 6 ? qd : qdd;
      const double x = v[3 * b + static_cast<std::size_t>(k % 3)];
      if (!std::isfinite(x))
        return m.bodies[b].name + "." + names[k] + " = " + (std::isnan(x) ? "nan" : x > 0 ? "inf" : "-inf");
    }
  return {};
}

// --partition and --threads belong to the partitioned solver
void checkPartitionOptions(const Settings& s, std::optional<int> partition, std::optional<int> threads) {
  if (s.solver != "partitioned" && (partition || threads))
    throw std::invalid_argument(std::string(partition ? "--partition" : "--threads") +
                                " applies to the partitioned solver only (add --solver partitioned)");
}

int cmdRun(const RunArgs& a) {
  Model model = io::readModelFile(a.model);
  applyOverrides(model, a);
  checkPartitionOptions(model.settings, a.partition, a.threads);
  cli::refuseOverwritingModel(a.model, a.out);
  System sys(model);
  auto solver = makeSolver(sys, model.settings, a.partition, a.threads, !a.quiet);
  SimulationOptions so = SimulationOptions::fromSettings(model.settings);
  so.track_energy = a.energy;
  so.interrupt = &g_signal;  // checked between steps too, not only at the reports
  Simulation sim(sys, *solver, so);
  // extra columns: reactions and efforts, then the energy balance
  std::vector<std::string> extra_names;
  if (a.reactions) extra_names = reactionColumns(model);
  const std::size_t n_reactions = extra_names.size();
  if (a.energy)
    for (const char* c : {"energy.kinetic", "energy.potential", "energy.dissipated", "energy.input"}) extra_names.push_back(c);
  std::vector<double> extra(extra_names.size(), 0.0);
  std::optional<output::CsvWriter> csv_file;
  try {
    csv_file.emplace(a.out, model, extra_names);
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(e.what());
  }
  output::CsvWriter& csv = *csv_file;
  if (!a.quiet && sim.degreesOfFreedom() == 0 && sys.nc() > 0)
    std::printf("no degrees of freedom (%d coordinates, %d constraints): kinematic analysis at each report time\n",
                sys.nq(), sys.nc());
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
    const std::string bad = nonFinite(model, q, qd, qdd);
    if (!bad.empty()) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.9g", t);
      overflow = std::string("the state is not finite at t = ") + buf + " s (" + bad +
                 "): the model's numbers overflow or the analysis broke down";
      return false;
    }
    if (a.reactions) computeReactions(sys, sim.analyzer().evaluation(), q, lambda, extra.data());
    if (a.energy) {
      double* e = extra.data() + n_reactions;
      e[0] = sys.kineticEnergy(qd);
      e[1] = sys.potentialEnergy(t, q);
      e[2] = sim.dissipatedEnergy();
      e[3] = sim.inputEnergy();
      const double balance = e[0] + e[1] + e[2] - e[3];
      if (csv.rows() == 0) balance0 = balance;
      balance_drift = std::max(balance_drift, std::abs(balance - balance0));
    }
    for (double v : extra)
      if (!std::isfinite(v)) {
        overflow = "a reaction or energy is not finite at t = " + std::to_string(t) + " s";
        return false;
      }
    csv.row(t, q, qd, qdd, extra.data());
    return true;
  });
  if (!overflow.empty()) {
    r.ok = false;
    r.error = overflow;
  }
  if (!a.quiet || !r.ok) {
    std::printf("model %s: %d bodies, %d joints, %d drivers, %d loads, nc = %d, solver %s (matrix %d x %d)\n",
                model.name.c_str(), sys.numBodies(), sys.numModelJoints(), sys.numJoints() - sys.numModelJoints(),
                static_cast<int>(model.loads.size()), sys.nc(), solver->name().c_str(), solver->matrixSize(),
                solver->matrixSize());
    std::printf("steps %ld accepted, %ld rejected, %ld failed, %ld evaluations; wall %.6f s\n", r.stats.steps,
                r.stats.rejected, r.stats.failed, r.stats.rhs_evals, r.wall_seconds);
    std::printf("largest constraint residual %.3e (position), %.3e (velocity); energy change %.3e of %.6g%s\n",
                r.max_position_residual, r.max_velocity_residual, r.max_energy_change, r.energy_initial,
                sys.hasUncountedWork() ? " (not conserved: dampers, drivers, actuators or follower and time-varying loads do work)" : "");
    if (a.energy)
      std::printf("energy balance: kinetic + potential + dissipated - input = %.6g, drift %.3e\n", balance0,
                  balance_drift);
    std::printf("wrote %d rows to %s\n", csv.rows(), a.out.c_str());
  }
  const int stopped_by = static_cast<int>(g_signal);  // read once: a signal after the run does not count
  signal(SIGINT, SIG_DFL);
  signal(SIGTERM, SIG_DFL);
  if (stopped_by) {
    char buf[120];
    std::snprintf(buf, sizeof buf, "interrupted (signal %d) after t = %.9g s: the rows up to then are in ", stopped_by,
                  t_last);
    printError(a.model + ": " + buf + a.out);
    return 128 + stopped_by;
  }
  if (!r.ok) {
    printError(a.model + ": " + r.error);
    return kExitFailed;
  }
  return 0;
}

// static equilibrium from the model's initial position: one row with reactions and efforts
int cmdStatics(const std::string& path, const std::string& out, bool quiet) {
  Model model = io::readModelFile(path);
  const System sys(model);
  std::vector<double> q, qd, lambda;
  sys.initialState(q, qd);
  cli::refuseOverwritingModel(path, out);
  const StaticsResult r = solveStatics(sys, 0.0, q, lambda);
  if (!r.ok) {
    printError(path + ": " + r.error);
    return kExitFailed;
  }
  const std::vector<std::string> cols = reactionColumns(model);
  std::vector<double> extra(cols.size(), 0.0);
  Evaluation ev = sys.makeEvaluation();
  const std::vector<double> zero(q.size(), 0.0);
  sys.evaluate(0.0, q.data(), zero.data(), System::kJacobian, ev);
  computeReactions(sys, ev, q.data(), lambda.data(), extra.data());
  for (const std::vector<double>* v : {&q, &extra})
    for (double x : *v)
      if (!std::isfinite(x)) {
        printError(path + ": statics: the equilibrium or its reactions are not finite");
        return kExitFailed;
      }
  std::optional<output::CsvWriter> csv;
  try {
    csv.emplace(out, model, cols);
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(e.what());
  }
  csv->row(0.0, q.data(), zero.data(), zero.data(), extra.data());
  if (!quiet)
    std::printf("static equilibrium of %s after %d Newton iterations: |Phi_q^T lambda - Q| = %.3e, |Phi| = %.3e -> %s\n",
                model.name.c_str(), r.iterations, r.force_residual, r.constraint_residual, out.c_str());
  return 0;
}

int cmdMatrix(const std::string& path, const std::string& out, const std::string& order) {
  Model model = io::readModelFile(path);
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

int cmdBench(const std::string& path, const std::string& solver_name, const std::string& order, long evals,
             std::optional<int> partition, std::optional<int> threads) {
  Model model = io::readModelFile(path);
  model.settings.solver = solver_name;
  model.settings.ordering = order;
  checkPartitionOptions(model.settings, partition, threads);
  System sys(model);
  auto solver = makeSolver(sys, model.settings, partition, threads, false);
  SimulationOptions so;
  Simulation sim(sys, *solver, so);
  std::vector<double> q, qd, qdd(static_cast<std::size_t>(sys.nq()));
  sys.initialState(q, qd);
  sim.assemble(0.0, q, qd);
  Analyzer& an = sim.analyzer();
  if (!an.acceleration(0.0, q.data(), qd.data(), qdd.data(), nullptr).ok())
    throw std::runtime_error("acceleration analysis failed at the initial state");
  const auto t0 = std::chrono::steady_clock::now();
  for (long k = 0; k < evals; ++k) an.acceleration(0.0, q.data(), qd.data(), qdd.data(), nullptr);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("model=%s solver=%s nq=%d nc=%d matrix=%d evals=%ld\n", model.name.c_str(), solver->name().c_str(),
              sys.nq(), sys.nc(), solver->matrixSize(), evals);
  std::printf("us_per_eval=%.6g\n", 1e6 * s / static_cast<double>(evals));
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
  CLI::App app{"skymbd: dynamic analysis of planar constrained multibody systems\n"
               "(Cartesian coordinates, local parametrization, skyline solver)\n"
               "exit codes: 0 success, 1 usage, 2 bad model file or option value, 3 the analysis failed,\n"
               "130/143 stopped by SIGINT/SIGTERM",
               "skymbd"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "skymbd 0.1");
  app.set_help_all_flag("--help-all", "Print the help of every command and option and exit");

  const auto solvers = CLI::IsMember({"proposed", "conventional", "partitioned"});
  const auto orderings = CLI::IsMember({"natural", "sloan", "rcm", "shuffled"});

  RunArgs ra;
  auto* run = app.add_subcommand("run", "simulate a model with RKF45 and write the report times as CSV");
  run->add_option("model", ra.model, "model file (YAML or JSON, see docs/model-format.md)")->required();
  run->add_option("-o,--output", ra.out, "result CSV: t, then per body x,y,phi,vx,vy,w,ax,ay,alpha")->required();
  run->add_option("--solver", ra.solver, "linear solver: proposed (default), conventional or partitioned")->check(solvers);
  run->add_option("--partition", ra.partition,
                  "partitioned: split automatically into K subsystems (METIS) instead of the model's subsystems")
      ->transform(positiveCount(100000));
  run->add_option("--threads", ra.threads, "partitioned: threads (default: all cores)")->transform(positiveCount(1024));
  run->add_option("--order", ra.ordering, "joint ordering of the proposed solver: sloan (default), natural, rcm, shuffled")
      ->check(orderings);
  run->add_option("--t-end", ra.t_end, "end time [s] (default 5 or the model's)")->check(positiveFinite());
  run->add_option("--report-step", ra.report_step, "report interval [s] (default 0.05 or the model's)")
      ->check(positiveFinite());
  run->add_option("--tol", ra.tol, "RKF45 error tolerance, in (0, 1) (default 1e-4 or the model's)")->check(openUnit());
  run->add_option("--nr-tol", ra.nr_tol,
                  "Newton-Raphson tolerance of the position projection, in (0, 1) (default 1e-3 or the model's)")
      ->check(openUnit());
  run->add_option("--max-steps", ra.max_steps, "stop after this many steps (default 1e7)")
      ->transform(positiveCount(1000000000000L));
  run->add_flag("-q,--quiet", ra.quiet, "print nothing on success");
  run->add_flag("--reactions", ra.reactions,
                "add <joint>.fx,.fy,.tz (force and moment on body_j, moment about point_j) and <driver>.effort columns");
  run->add_flag("--energy", ra.energy,
                "add energy.kinetic,.potential,.dissipated,.input columns (kinetic + potential + dissipated - input is "
                "constant)");

  std::string mpath, mout, morder = "sloan";
  auto* matrix = app.add_subcommand("matrix", "write C = Phi_q M^-1 Phi_q^T at the initial state (Matrix Market)");
  matrix->add_option("model", mpath, "model file")->required();
  matrix->add_option("-o,--output", mout, "Matrix Market file")->required();
  matrix->add_option("--order", morder, "joint ordering: natural, sloan (default), rcm, shuffled")->check(orderings);

  cli::PatternArgs pa;
  auto* pattern =
      app.add_subcommand("pattern", "draw the pattern of C with its skyline (PNG) and print size, profile, bandwidth");
  pattern->add_option("model", pa.model, "model file")->required();
  pattern->add_option("-o,--output", pa.out, "PNG file")->required();
  pattern->add_option("--order", pa.order, "joint ordering: natural, sloan (default), rcm, shuffled")->check(orderings);
  pattern->add_option("--cell", pa.cell, "pixels per matrix entry, 1 to 64 (default: 720 / rows, from 1 to 48)")
      ->transform(positiveCount(64));

  std::string spath, sout;
  bool squiet = false;
  auto* statics = app.add_subcommand(
      "statics", "static equilibrium from the model's initial position (drivers held at t = 0): one CSV row with reactions");
  statics->add_option("model", spath, "model file")->required();
  statics->add_option("-o,--output", sout, "result CSV: the usual columns (velocities 0), reactions and efforts")->required();
  statics->add_flag("-q,--quiet", squiet, "print nothing on success");

  std::string gkind;
  int gn = 7;
  auto* gen = app.add_subcommand("gen", "print a canonical mechanism as a model file");
  gen->add_option("kind", gkind, "chain, fourbar, chain6-split (chain6 in two subsystems, J4 the interface) or ladder")
      ->required()
      ->check(CLI::IsMember({"chain", "fourbar", "chain6-split", "ladder"}));
  gen->add_option("N", gn, "links of the chain or of each ladder rail, 1 to 100000 (default 7)")->transform(positiveCount(100000));

  std::string bpath, bsolver = "proposed", border = "sloan";
  long bevals = 1000;
  auto* bench = app.add_subcommand("bench", "time one acceleration analysis: prints us_per_eval");
  bench->add_option("model", bpath, "model file")->required();
  std::optional<int> bpartition, bthreads;
  bench->add_option("--solver", bsolver, "proposed (default), conventional or partitioned")->check(solvers);
  bench->add_option("--partition", bpartition, "partitioned: K subsystems (default: the model's, else 2)")
      ->transform(positiveCount(100000));
  bench->add_option("--threads", bthreads, "partitioned: threads (default: all cores)")->transform(positiveCount(1024));
  bench->add_option("--order", border, "joint ordering of the proposed solver: sloan (default), natural, rcm, shuffled")
      ->check(orderings);
  bench->add_option("--evals", bevals, "number of evaluations timed (default 1000)")
      ->transform(positiveCount(1000000000000L));

  // no command, or an unknown one: said plainly (CLI11 says "A subcommand is required")
  if (argc < 2) {
    printError("a command is required: run, statics, matrix, pattern, gen or bench (see skymbd --help)");
    return kExitUsage;
  }
  const std::string_view first = argv[1];
  if (!first.empty() && first[0] != '-' && first != "run" && first != "statics" && first != "matrix" && first != "pattern" &&
      first != "gen" && first != "bench") {
    printError(std::string("unknown command '") + argv[1] + "' (run, statics, matrix, pattern, gen, bench; see skymbd --help)");
    return kExitUsage;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);  // --help, --help-all, --version: printed on stdout, exit 0
  } catch (const CLI::ParseError& e) {
    std::string help = "skymbd";
    for (const CLI::App* sub : app.get_subcommands()) help += " " + sub->get_name();
    printError(std::string(e.what()) + " (see " + help + " --help)");
    const bool bad_value = dynamic_cast<const CLI::ValidationError*>(&e) || dynamic_cast<const CLI::ConversionError*>(&e);
    return bad_value ? kExitBadInput : kExitUsage;
  }
  try {
    if (*run) return cmdRun(ra);
    if (*statics) return cmdStatics(spath, sout, squiet);
    if (*matrix) return cmdMatrix(mpath, mout, morder);
    if (*pattern) return cli::cmdPattern(pa);
    if (*gen) {
      const Model g = gkind == "chain"          ? io::makeChain(gn)
                      : gkind == "chain6-split" ? io::makeChain6Split()
                      : gkind == "ladder"       ? io::makeLadder(gn, 3)
                                                : io::makeFourbar();
      std::cout << io::writeModelYaml(g);
      return 0;
    }
    if (*bench) return cmdBench(bpath, bsolver, border, bevals, bpartition, bthreads);
  } catch (const ModelError& e) {
    printError(e.what());
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    printError(e.what());
    return kExitBadInput;
  } catch (const AssemblyError& e) {
    printError((*run ? ra.model : *statics ? spath : *matrix ? mpath : *pattern ? pa.model : bpath) + ": " + e.what());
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
