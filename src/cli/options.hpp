// The skymbd command line's options: the CLI11 app of every command, parsed into plain structs
// without running anything. src/cli/main.cpp runs what it parses; fuzz/cli_options_fuzz.cpp
// and tests/fuzz_regression_test.cpp parse only. Header-only (CLI11 is too).
//
// To add an option: a field in the command's *Args struct and one line in its add*Options
// function below; main.cpp reads the field.
#pragma once

#include "cli/animate.hpp"
#include "cli/check.hpp"
#include "cli/pattern.hpp"
#include "cli/plot.hpp"
#include "integrate/integrator.hpp"
#include "model/model.hpp"
#include "model/text.hpp"

#include <CLI/CLI.hpp>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>

namespace skymbd::cli {

inline constexpr int kExitUsage = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitFailed = 3;

/// One printable line: an error message never spans lines.
inline std::string oneLine(const std::string& s) { return printable(s, std::string::npos, true); }

/// The whole text as a double, or nothing.
inline std::optional<double> parseDouble(const std::string& s) {
  double v = 0.0;
  const char* b = s.data();
  const char* e = s.data() + s.size();
  if (b != e && *b == '+') ++b;
  const auto r = std::from_chars(b, e, v);
  if (r.ec != std::errc() || r.ptr != e) return std::nullopt;
  return v;
}

// option checks, so that a bad value is reported against the option that carries it
inline CLI::Validator positiveFinite() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        const auto v = parseDouble(s);
        if (!v || !std::isfinite(*v) || !(*v > 0.0)) return "must be a positive number, got '" + s + "'";
        return {};
      },
      "POSITIVE", "positive");
}
inline CLI::Validator openUnit() {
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
inline CLI::Validator positiveCount(long max) {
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

inline CLI::Validator filePath() {
  return CLI::Validator(
      [](std::string& s) -> std::string { return s.empty() ? "must name a file, got an empty path" : std::string(); },
      "PATH", "path");
}

/// The commands, and the limits their count options take.
enum class Command { none, run, statics, matrix, pattern, gen, bench, check, plot, animate, sweep };

/// The command names, as `skymbd --help` lists them.
inline constexpr const char* kCommandNames[] = {"run", "check", "statics", "matrix", "pattern", "plot", "animate", "gen", "bench", "sweep"};
inline constexpr const char* kCommandList = "run, check, statics, matrix, pattern, plot, animate, gen, bench or sweep";
inline constexpr long kMaxPartition = 100000;
inline constexpr long kMaxThreads = 1024;
inline constexpr long kMaxCell = 64;
inline constexpr long kMaxGenN = 1000000;
inline constexpr long kMaxSteps = 1000000000000L;
inline constexpr long kMaxEvals = 1000000000000L;
inline constexpr long kMaxEvery = 1000000000L;
inline constexpr long kMaxJobs = 1024;

struct RunArgs {
  std::string model, out;
  std::optional<std::string> solver, ordering;
  std::optional<double> t_end, report_step, tol, nr_tol;
  std::optional<long> max_steps;
  std::optional<int> partition, threads;
  std::optional<std::string> integrator, error_norm, projection;
  std::optional<double> rtol, atol, fixed_step;
  bool quiet = false;
  bool reactions = false;
  bool energy = false;
  std::string redundant = "remove";
  std::string animate;  ///< also write the animation (HTML) of the run here
  std::optional<std::string> bodies;  ///< --bodies: only these bodies' columns, comma-separated (none: every body)
  long every = 1;                   ///< --every: every K-th report time (the first, t = 0, included)
};
struct StaticsArgs {
  std::string model, out;
  bool quiet = false;
  std::string redundant = "remove";
};
struct MatrixArgs {
  std::string model, out, order = "sloan";
};
// PatternArgs: cli/pattern.hpp
struct GenArgs {
  std::string kind;
  int n = 7;
  double stiffness = 1e5, damping = 1.0;  ///< springchain
};
struct BenchArgs {
  std::string model, solver = "proposed", order = "sloan";
  long evals = 1000;
  std::optional<int> partition, threads;
};

struct SweepArgs {
  std::string study, out;
  int jobs = 1;         ///< runs at a time in this process (threads)
  bool quiet = false;
  bool timing = false;  ///< a last column wall_s (the table then differs from one sweep to the next)
};

/// A parsed command line: the command and its arguments (the other commands' stay at their defaults).
struct Options {
  Command command = Command::none;
  RunArgs run;
  StaticsArgs statics;
  MatrixArgs matrix;
  PatternArgs pattern;
  GenArgs gen;
  BenchArgs bench;
  CheckArgs check;
  PlotArgs plot;
  AnimateArgs animate;
  SweepArgs sweep;

  /// The model file the command reads (empty for gen).
  std::string modelPath() const {
    switch (command) {
      case Command::run: return run.model;
      case Command::statics: return statics.model;
      case Command::matrix: return matrix.model;
      case Command::pattern: return pattern.model;
      case Command::bench: return bench.model;
      case Command::check: return check.model;
      case Command::plot: return plot.csv;
      case Command::animate: return animate.model;
      case Command::sweep: return sweep.study;
      default: return {};
    }
  }
};

/// What the command line asks for: a command to run (parsed), or an exit now with exit_code,
/// after writing out on standard output (--help, --help-all, --version; exit code 0) or error
/// as one line "skymbd: <error>" on standard error (a usage error, 1, or a bad option value, 2).
struct ParseOutcome {
  bool parsed = false;
  int exit_code = 0;
  std::string out;
  std::string error;
  Options options;
};

// the names a choice takes
inline CLI::Validator solverNames() { return CLI::IsMember({"proposed", "conventional", "partitioned"}); }
inline CLI::Validator orderingNames() { return CLI::IsMember({"natural", "sloan", "rcm", "shuffled"}); }
inline CLI::Validator genKinds() { return CLI::IsMember({"chain", "springchain", "fourbar", "chain6-split", "ladder", "spatial-chain"}); }

// each command's options, bound to its struct (which must outlive the app's parse)
inline void addRedundantOption(CLI::App& cmd, std::string& value) {
  cmd.add_option("--redundant", value,
                 "redundant constraints: remove (default: removed at the initial state with a warning naming each, as "
                 "ADAMS does) or error (exit 2)")
      ->check(CLI::IsMember({"remove", "error"}));
}

inline CLI::App* addRunOptions(CLI::App& app, RunArgs& a) {
  auto* run = app.add_subcommand("run", "simulate a model (RKF45 or another integrator) and write the report times as CSV or HDF5");
  run->add_option("model", a.model, "model file (YAML or JSON, see docs/model-format.md)")->check(filePath())->required();
  run->add_option("-o,--output", a.out,
                  "result file: CSV (t, then per body x,y,phi,vx,vy,w,ax,ay,alpha), or HDF5 when it ends in .h5 or .hdf5 "
                  "(datasets t, q, qd, qdd, lambda, extra: docs/output.md)")
      ->check(filePath())
      ->required();
  run->add_option("--solver", a.solver, "linear solver: proposed (default), conventional or partitioned")
      ->check(solverNames());
  run->add_option("--partition", a.partition,
                  "partitioned: split automatically into K subsystems (METIS) instead of the model's subsystems")
      ->transform(positiveCount(kMaxPartition));
  run->add_option("--threads", a.threads, "partitioned: threads (default: all cores)")->transform(positiveCount(kMaxThreads));
  run->add_option("--order", a.ordering, "joint ordering of the proposed solver: sloan (default), natural, rcm, shuffled")
      ->check(orderingNames());
  run->add_option("--t-end", a.t_end, "end time [s] (default 5 or the model's)")->check(positiveFinite());
  run->add_option("--report-step", a.report_step, "report interval [s] (default 0.05 or the model's)")
      ->check(positiveFinite());
  run->add_option("--integrator", a.integrator,
                  "rkf45 (the paper's, default), dopri5 (Dormand-Prince 5(4), PI control, dense output), tsit5 "
                  "(Tsitouras 5(4), as dopri5 with smaller error coefficients), bs32 "
                  "(Bogacki-Shampine 3(2)), rk4 (fixed steps only), or for stiff models genalpha (generalized-alpha, "
                  "= implicit) and bdf (SUNDIALS CVODE's BDF, orders 1-5); the implicit methods use the rms norm")
      ->check(CLI::IsMember(std::vector<std::string>(std::begin(kIntegratorNames), std::end(kIntegratorNames))));
  run->add_option("--error-norm", a.error_norm,
                  "paper (max norm of the error per unit step against --tol, default) or rms (weighted RMS norm against "
                  "--rtol, --atol, as SUNDIALS)")
      ->check(CLI::IsMember(std::vector<std::string>(std::begin(kErrorNormNames), std::end(kErrorNormNames))));
  run->add_option("--tol", a.tol, "error tolerance of the paper's norm, in (0, 1) (default 1e-4 or the model's)")
      ->check(openUnit());
  run->add_option("--rtol", a.rtol, "rms norm: relative tolerance, in (0, 1) (default --tol)")->check(openUnit());
  run->add_option("--atol", a.atol, "rms norm: absolute tolerance, in (0, 1) (default --rtol)")->check(openUnit());
  run->add_option("--fixed-step", a.fixed_step,
                  "every step H [s], no error control, projection every step (real time; any integrator)")
      ->check(positiveFinite());
  run->add_option("--nr-tol", a.nr_tol,
                  "Newton-Raphson tolerance of the position projection, in (0, 1) (default 1e-3 or the model's)")
      ->check(openUnit());
  run->add_option("--projection", a.projection,
                  "always (the position analysis corrects q after every step: the paper's, default) or violated (only "
                  "where |Phi| exceeds --nr-tol (bdf: its own, at most 1/100 of rtol and atol), as Simbody; the "
                  "velocities are projected after every step either way)")
      ->check(CLI::IsMember(std::vector<std::string>(std::begin(kProjectionNames), std::end(kProjectionNames))));
  run->add_option("--max-steps", a.max_steps, "stop after this many steps (default 1e7)")
      ->transform(positiveCount(kMaxSteps));
  run->add_flag("-q,--quiet", a.quiet, "print nothing on success (warnings still go to stderr)");
  addRedundantOption(*run, a.redundant);
  run->add_flag("--reactions", a.reactions,
                "add <joint>.fx,.fy,.tz (force and moment on body_j, moment about point_j) and <driver>.effort columns");
  run->add_flag("--energy", a.energy,
                "add energy.kinetic,.potential,.dissipated,.input columns (kinetic + potential + dissipated - input is "
                "constant)");
  run->add_option("--animate", a.animate,
                  "also write the animation of the run to this HTML file (as skymbd animate does)")
      ->check(filePath());
  run->add_option("--bodies", a.bodies,
                  "write only these bodies' columns, comma-separated (in model order; the extra columns stay whole)");
  run->add_option("--every", a.every, "write every K-th report time only (t = 0, then every K-th after it; default 1)")
      ->transform(positiveCount(kMaxEvery));
  return run;
}

inline CLI::App* addCheckOptions(CLI::App& app, CheckArgs& a) {
  auto* check = app.add_subcommand(
      "check", "what the model is and whether it will run: bodies, joints, degrees of freedom (Gruebler and rank), "
               "redundant joints, assembly, C's profile by order, the partition; exit 0 when it will run, 2 when not");
  check->add_option("model", a.model, "model file")->check(filePath())->required();
  return check;
}

inline CLI::App* addPlotOptions(CLI::App& app, PlotArgs& a) {
  auto* plot = app.add_subcommand("plot", "line plots of a result's columns (gnuplot): PNG or SVG");
  plot->add_option("result", a.csv, "result file, CSV or HDF5 (skymbd run -o)")->check(filePath())->required();
  plot->add_option("--y", a.y, "columns to plot, comma-separated (e.g. link7.ax,link7.ay)")->required()->delimiter(',');
  plot->add_option("--x", a.x, "column of the horizontal axis (default t)");
  plot->add_option("-o,--output", a.out, "image file: .png or .svg")->check(filePath())->required();
  plot->add_option("--title", a.title, "title (default: the result's file name)");
  plot->add_option("--width", a.width, "width in pixels, 100 to 8192 (default 800)")->check(CLI::Range(100, 8192));
  plot->add_option("--height", a.height, "height in pixels, 100 to 8192 (default 500)")->check(CLI::Range(100, 8192));
  return plot;
}

inline CLI::App* addAnimateOptions(CLI::App& app, AnimateArgs& a) {
  auto* animate = app.add_subcommand(
      "animate", "one self-contained HTML file that plays the mechanism of a result, with plots below it");
  animate->add_option("model", a.model, "model file")->check(filePath())->required();
  animate->add_option("result", a.csv, "result file of that model, CSV or HDF5 (skymbd run -o)")->check(filePath())->required();
  animate->add_option("-o,--output", a.out, "HTML file")->check(filePath())->required();
  animate->add_option("--plot", a.plot,
                      "columns plotted below the mechanism, comma-separated (default: the traced body's x and y; spatial: x, y, z)")
      ->delimiter(',');
  animate->add_option("--trace", a.trace,
                      "the point whose path is drawn: BODY (its centre) or BODY@sx,sy (a spatial model: BODY@sx,sy,sz; in "
                      "the body's frame; default: the last body's farthest joint point)");
  return animate;
}

inline CLI::App* addMatrixOptions(CLI::App& app, MatrixArgs& a) {
  auto* matrix = app.add_subcommand("matrix", "write C = Phi_q M^-1 Phi_q^T at the initial state (Matrix Market)");
  matrix->add_option("model", a.model, "model file")->check(filePath())->required();
  matrix->add_option("-o,--output", a.out, "Matrix Market file")->check(filePath())->required();
  matrix->add_option("--order", a.order, "joint ordering: natural, sloan (default), rcm, shuffled")
      ->check(orderingNames());
  return matrix;
}

inline CLI::App* addPatternOptions(CLI::App& app, PatternArgs& a) {
  auto* pattern =
      app.add_subcommand("pattern", "draw the pattern of C with its skyline (PNG) and print size, profile, bandwidth");
  pattern->add_option("model", a.model, "model file")->check(filePath())->required();
  pattern->add_option("-o,--output", a.out, "PNG file")->check(filePath())->required();
  pattern->add_option("--order", a.order, "joint ordering: natural, sloan (default), rcm, shuffled")
      ->check(orderingNames());
  pattern->add_option("--cell", a.cell, "pixels per matrix entry, 1 to 64 (default: 720 / rows, from 1 to 48)")
      ->transform(positiveCount(kMaxCell));
  return pattern;
}

inline CLI::App* addStaticsOptions(CLI::App& app, StaticsArgs& a) {
  auto* statics = app.add_subcommand(
      "statics", "static equilibrium from the model's initial position (drivers held at t = 0): one CSV (or HDF5) row with reactions");
  statics->add_option("model", a.model, "model file")->check(filePath())->required();
  statics->add_option("-o,--output", a.out,
                      "result CSV (HDF5 when it ends in .h5 or .hdf5): the usual columns (velocities 0), reactions and efforts")
      ->check(filePath())
      ->required();
  statics->add_flag("-q,--quiet", a.quiet, "print nothing on success (warnings still go to stderr)");
  addRedundantOption(*statics, a.redundant);
  return statics;
}

inline CLI::App* addGenOptions(CLI::App& app, GenArgs& a) {
  auto* gen = app.add_subcommand("gen", "print a canonical mechanism as a model file");
  gen->add_option("kind", a.kind,
                  "chain, springchain (chain with a rotational spring-damper at every joint: stiff), fourbar, chain6-split "
                  "(chain6 in two subsystems, J4 the interface), ladder or spatial-chain (the chain as a spatial model, "
                  "dimension: 3)")
      ->required()
      ->check(genKinds());
  gen->add_option("N", a.n, "links of the chain or of each ladder rail, 1 to 1000000 (default 7)")
      ->transform(positiveCount(kMaxGenN));
  gen->add_option("--stiffness", a.stiffness, "springchain: stiffness of the springs [N m/rad] (default 1e5)")
      ->check(positiveFinite());
  gen->add_option("--damping", a.damping, "springchain: damping of the springs [N m s/rad] (default 1)")
      ->check(CLI::NonNegativeNumber);
  return gen;
}

inline CLI::App* addBenchOptions(CLI::App& app, BenchArgs& a) {
  auto* bench = app.add_subcommand("bench", "time one acceleration analysis: prints us_per_eval");
  bench->add_option("model", a.model, "model file")->check(filePath())->required();
  bench->add_option("--solver", a.solver, "proposed (default), conventional or partitioned")
      ->check(solverNames());
  bench->add_option("--partition", a.partition, "partitioned: K subsystems (default: the model's, else 2)")
      ->transform(positiveCount(kMaxPartition));
  bench->add_option("--threads", a.threads, "partitioned: threads (default: all cores)")->transform(positiveCount(kMaxThreads));
  bench->add_option("--order", a.order, "joint ordering of the proposed solver: sloan (default), natural, rcm, shuffled")
      ->check(orderingNames());
  bench->add_option("--evals", a.evals, "number of evaluations timed (default 1000)")->transform(positiveCount(kMaxEvals));
  return bench;
}

inline CLI::App* addSweepOptions(CLI::App& app, SweepArgs& a) {
  auto* sweep = app.add_subcommand(
      "sweep", "a design study: many runs of a model with parameters varied (grid, list, random), one table row per "
               "run, CSV or HDF5 (docs/sweep.md); in parallel with --jobs, across machines with mpirun");
  sweep->add_option("study", a.study, "study file (YAML, see docs/sweep.md)")->check(filePath())->required();
  sweep->add_option("-o,--output", a.out,
                    "table CSV: run, parameters, outputs, steps, status, error (HDF5 when it ends in .h5 or .hdf5)")
      ->check(filePath())
      ->required();
  sweep->add_option("--jobs", a.jobs, "runs at a time in this process, 1 to 1024 (default 1; under mpirun: per rank)")
      ->transform(positiveCount(kMaxJobs));
  sweep->add_flag("-q,--quiet", a.quiet, "print nothing on success (failed runs are still counted on stderr)");
  sweep->add_flag("--timing", a.timing, "add a last column wall_s: each run's wall time (the table then differs between sweeps)");
  return sweep;
}

/// Parses argv (argv[0] the program) into the command and its arguments; runs nothing, prints nothing.
inline ParseOutcome parseCommandLine(int argc, const char* const* argv) {
  ParseOutcome r;
  Options& o = r.options;
  CLI::App app{"skymbd: dynamic analysis of planar constrained multibody systems\n"
               "(Cartesian coordinates, local parametrization, skyline solver)\n"
               "exit codes: 0 success, 1 usage, 2 bad model file or option value, 3 the analysis failed,\n"
               "130/143 stopped by SIGINT/SIGTERM",
               "skymbd"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "skymbd 0.1");
  app.set_help_all_flag("--help-all", "Print the help of every command and option and exit");

  const std::pair<Command, CLI::App*> commands[] = {
      {Command::run, addRunOptions(app, o.run)},
      {Command::matrix, addMatrixOptions(app, o.matrix)},
      {Command::pattern, addPatternOptions(app, o.pattern)},
      {Command::statics, addStaticsOptions(app, o.statics)},
      {Command::gen, addGenOptions(app, o.gen)},
      {Command::bench, addBenchOptions(app, o.bench)},
      {Command::check, addCheckOptions(app, o.check)},
      {Command::plot, addPlotOptions(app, o.plot)},
      {Command::animate, addAnimateOptions(app, o.animate)},
      {Command::sweep, addSweepOptions(app, o.sweep)},
  };

  const auto fail = [&r](int code, std::string message) {
    r.exit_code = code;
    r.error = std::move(message);
    return std::move(r);
  };
  // no command, or an unknown one: said plainly (CLI11 says "A subcommand is required")
  if (argc < 2) return fail(kExitUsage, std::string("a command is required: ") + kCommandList + " (see skymbd --help)");
  const std::string_view first = argv[1];
  bool known = false;
  for (const char* name : kCommandNames) known = known || first == name;
  if (!first.empty() && first[0] != '-' && !known)
    return fail(kExitUsage, std::string("unknown command '") + argv[1] + "' (" + kCommandList + "; see skymbd --help)");
  if (!first.empty() && first[0] == '-' && first != "--help" && first != "-h" && first != "--help-all" && first != "--version")
    return fail(kExitUsage, std::string("unknown option '") + argv[1] + "' before the command (a command comes first: " +
                                kCommandList + "; see skymbd --help)");
  // an option that takes a value, followed by another option: CLI11 takes the option as the
  // value and then reports it as a bad value ("--order: --quiet not in {...}")
  for (const auto& entry : commands) {
    const CLI::App* sub = entry.second;  // (clang 14 cannot capture a structured binding)
    if (argc < 2 || sub->get_name() != argv[1]) continue;
    auto optionNamed = [sub](std::string_view w) -> const CLI::Option* {
      for (const CLI::Option* opt : sub->get_options()) {
        for (const std::string& n : opt->get_lnames())
          if (w == "--" + n) return opt;
        for (const std::string& n : opt->get_snames())
          if (w == "-" + n) return opt;
      }
      return nullptr;
    };
    for (int k = 2; k + 1 < argc; ++k) {
      const CLI::Option* opt = optionNamed(argv[k]);
      const std::string_view next = argv[k + 1];
      if (opt && opt->get_items_expected_min() > 0 && (optionNamed(next) || next == "--help" || next == "-h"))
        return fail(kExitUsage, std::string(argv[k]) + " needs a value, but '" + std::string(next) +
                                    "' follows it, an option (see skymbd " + argv[1] + " --help)");
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    // --help, --help-all, --version: printed on stdout, exit 0
    std::ostringstream out, err;
    r.exit_code = app.exit(e, out, err);
    r.out = out.str();
    return r;
  } catch (const CLI::ParseError& e) {
    std::string help = "skymbd";
    for (const CLI::App* sub : app.get_subcommands()) help += " " + sub->get_name();
    const bool bad_value = dynamic_cast<const CLI::ValidationError*>(&e) || dynamic_cast<const CLI::ConversionError*>(&e);
    return fail(bad_value ? kExitBadInput : kExitUsage, std::string(e.what()) + " (see " + help + " --help)");
  }
  for (const auto& [command, sub] : commands)
    if (*sub) o.command = command;
  r.parsed = true;
  return r;
}

}  // namespace skymbd::cli
