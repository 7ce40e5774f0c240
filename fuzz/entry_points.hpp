// What the fuzz targets do with one input, shared with tests/fuzz_regression_test.cpp (which
// feeds the inputs in fuzz/findings/ through the same code). Header-only: the fuzz binaries and
// the test link skymbd::core and nothing else of their own.
//
// A clean outcome is an accepted or a rejected input. An invariant that breaks throws Finding;
// an exception the CLI would not report as bad input (anything but the ones caught below)
// propagates; a crash or a sanitizer report is a crash. All three are findings.
#pragma once

#include "analysis/simulation.hpp"
#include "assembly/system.hpp"
#include "cli/options.hpp"
#include "io/model_io.hpp"
#include "io/yaml_tree.hpp"
#include "model/model.hpp"
#include "analysis/redundancy.hpp"
#include "solvers/linear_solver.hpp"
#include "solvers/partitioned.hpp"

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace skymbd::fuzz {

/// An invariant of the code under test that an input broke.
class Finding : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

enum class Verdict { skipped, rejected, accepted };

/// Work bounds per input, so that a short run makes progress.
inline constexpr std::size_t kMaxModelBytes = 64 * 1024;
inline constexpr std::size_t kMaxSystemBodies = 2000;   ///< larger models: read only
inline constexpr std::size_t kMaxAssemblyBodies = 16;   ///< larger models: no solver, no assembly
inline constexpr std::size_t kMaxCommandBytes = 4096;
inline constexpr std::size_t kMaxCommandWords = 64;

/// The name the model text stands under in messages.
inline constexpr const char* kModelName = "fuzz.yaml";

namespace detail {

inline void require(bool ok, const std::string& what) {
  if (!ok) throw Finding(what);
}

// no control byte (the messages are one printable line)
inline bool isOneLine(const std::string& s) {
  for (unsigned char c : s)
    if (c < 0x20 || c == 0x7f) return false;
  return true;
}

// a ModelError must be one line "fuzz.yaml:LINE:COL: message" (or "fuzz.yaml: message")
inline void checkModelError(const ModelError& e, const char* stage) {
  const std::string w = e.what();
  require(isOneLine(w), std::string(stage) + ": ModelError message is not one printable line: " + w);
  require(w.rfind(std::string(kModelName) + ":", 0) == 0, std::string(stage) + ": ModelError does not name the file: " + w);
  require(!e.detail().empty(), std::string(stage) + ": ModelError without a message: " + w);
}

// the System, one evaluation of everything at the initial state, the energies; for small models
// the model's solver, the initial assembly and one acceleration analysis
inline void exercise(const Model& m) {
  System sys(m);
  require(sys.numBodies() == static_cast<int>(m.bodies.size()), "System: body count differs from the model's");
  std::vector<double> q, qd;
  sys.initialState(q, qd);
  require(q.size() == static_cast<std::size_t>(sys.nq()) && qd.size() == q.size(), "System: initial state size");
  Evaluation ev = sys.makeEvaluation();
  sys.evaluate(0.0, q.data(), qd.data(), System::kAll | System::kForceJacobians, ev);
  (void)sys.maxViolation(ev);
  (void)sys.energy(0.0, q.data(), qd.data());
  double dissipated = 0.0, input = 0.0;
  sys.loadPower(0.0, q.data(), qd.data(), dissipated, input);
  if (m.bodies.size() > kMaxAssemblyBodies) return;
  // redundant constraints, as the CLI removes them before any solver is set up
  const RedundancyReport red = removeRedundantConstraints(sys);
  require(isOneLine(red.singular), "redundancy: the singular-state message is not one printable line: " + red.singular);
  for (const std::string& l : describeRedundancy(sys, red))
    require(isOneLine(l) && !l.empty(), "redundancy: a warning is not one printable line: " + l);
  if (!red.singular.empty()) return;  // the CLI's exit code 3

  SolverOptions so;
  so.ordering = m.settings.ordering;
  so.threads = 1;
  std::unique_ptr<LinearSolver> solver;
  try {
    solver = makeLinearSolver(m.settings.solver, m, so);
    if (const auto* p = dynamic_cast<const PartitionedSolver*>(solver.get()))
      sys.setThreads(1, p->partition().body_subsystem);
    solver->analyze(sys);
  } catch (const std::invalid_argument&) {
    return;  // the CLI's exit code 2 (a model the solver cannot take)
  }
  SimulationOptions opt = SimulationOptions::fromSettings(m.settings);
  Simulation sim(sys, *solver, opt);
  try {
    sim.assemble(0.0, q, qd);
  } catch (const AssemblyError& e) {
    require(isOneLine(e.what()) && *e.what(), std::string("AssemblyError message is not one printable line: ") + e.what());
    return;  // the CLI's exit code 3
  }
  std::vector<double> qdd(q.size());
  std::vector<double> lambda(static_cast<std::size_t>(sys.nc()));
  (void)sim.analyzer().acceleration(0.0, q.data(), qd.data(), qdd.data(), lambda.data());
}

}  // namespace detail

/// The model reader on text, then (when it accepts) the round trip through the writer and the
/// System built from the model.
// the reader's fast scanner (io/yaml_tree.hpp), where it takes the text, gives yaml-cpp's tree
inline void checkFastTree(const std::string& text) {
  io::yaml::Tree fast, slow;
  if (!io::yaml::fastTree(text, fast)) return;
  try {
    io::yaml::buildTree(text, slow);
  } catch (const std::exception& e) {
    throw Finding(std::string("fast scanner: took a text that yaml-cpp rejects: ") + e.what());
  }
  const std::string d = io::yaml::treeDifference(fast, slow);
  detail::require(d.empty(), "fast scanner: its tree differs from yaml-cpp's: " + d);
}

inline Verdict checkModelText(const std::string& text) {
  if (text.size() > kMaxModelBytes) return Verdict::skipped;
  checkFastTree(text);
  Model m;
  try {
    m = io::readModelString(text, kModelName);
  } catch (const ModelError& e) {
    detail::checkModelError(e, "reader");
    return Verdict::rejected;
  }
  // readModelString validates (Model::validate and the elements' checks): a model it returns
  // has at least one body and every reference in range
  const bool spatial = m.dimension == 3;  // (its bodies and elements in m.spatial)
  detail::require(spatial ? !m.spatial.bodies.empty() && m.bodies.empty() : !m.bodies.empty(),
                  "reader: accepted a model without bodies");
  // the writer round-trips through the reader, and writing again gives the same text
  const std::string yaml = io::writeModelYaml(m);
  Model back;
  try {
    back = io::readModelString(yaml, kModelName);
  } catch (const ModelError& e) {
    throw Finding(std::string("round trip: the reader rejects what the writer wrote: ") + e.what() + "\n--- written:\n" + yaml);
  }
  detail::require(back.bodies.size() == m.bodies.size() && back.joints.size() == m.joints.size() &&
                      back.drivers.size() == m.drivers.size() && back.loads.size() == m.loads.size() &&
                      back.subsystems.size() == m.subsystems.size() && back.dimension == m.dimension &&
                      back.spatial.bodies.size() == m.spatial.bodies.size() &&
                      back.spatial.joints.size() == m.spatial.joints.size() &&
                      back.spatial.drivers.size() == m.spatial.drivers.size() &&
                      back.spatial.loads.size() == m.spatial.loads.size(),
                  "round trip: element counts differ\n--- written:\n" + yaml);
  const std::string again = io::writeModelYaml(back);
  detail::require(again == yaml, "round trip: writing the model read back gives another text\n--- first:\n" + yaml +
                                     "--- second:\n" + again);
  // (System takes planar models only, as yet: a spatial one is read, written and validated)
  if (!spatial && m.bodies.size() <= kMaxSystemBodies) detail::exercise(m);
  return Verdict::accepted;
}

/// The input as argv words: split on NUL bytes when there is one, else on line breaks (the
/// corpus files are one word a line). argv[0] is "skymbd".
inline std::vector<std::string> commandWords(const std::string& bytes) {
  const char sep = bytes.find('\0') != std::string::npos ? '\0' : '\n';
  std::vector<std::string> words{"skymbd"};
  std::size_t start = 0;
  while (start <= bytes.size() && words.size() <= kMaxCommandWords) {
    std::size_t end = bytes.find(sep, start);
    if (end == std::string::npos) end = bytes.size();
    if (!(end == bytes.size() && start == end && sep == '\n')) words.push_back(bytes.substr(start, end - start));
    start = end + 1;
  }
  return words;
}

/// The option parser on argv words: never runs a command; a refusal is exit code 1 or 2 with a
/// message of one printable line, --help and --version exit 0 with text for stdout; what it
/// accepts names a command and obeys the options' checks.
inline Verdict checkCommandLine(const std::string& bytes) {
  using namespace cli;
  if (bytes.size() > kMaxCommandBytes) return Verdict::skipped;
  const std::vector<std::string> words = commandWords(bytes);
  std::vector<const char*> argv;
  for (const std::string& w : words) argv.push_back(w.c_str());
  argv.push_back(nullptr);
  const ParseOutcome p = parseCommandLine(static_cast<int>(words.size()), argv.data());
  const auto require = detail::require;
  if (!p.parsed) {
    if (p.exit_code == 0) {
      require(!p.out.empty(), "exit code 0 without output (--help, --version)");
      require(p.error.empty(), "exit code 0 with an error: " + p.error);
    } else {
      require(p.exit_code == kExitUsage || p.exit_code == kExitBadInput,
              "exit code " + std::to_string(p.exit_code) + " for a command line");
      require(p.out.empty(), "an error with text for stdout");
      const std::string line = oneLine(p.error);
      require(!p.error.empty() && !line.empty(), "an error without a message");
      require(detail::isOneLine(line), "the error is not one printable line: " + line);
    }
    return Verdict::rejected;
  }
  require(p.exit_code == 0 && p.out.empty() && p.error.empty(), "parsed with an exit code or text");
  require(p.options.command != Command::none, "parsed without a command");
  // what the options' checks let through
  const Options& o = p.options;
  const auto finitePositive = [](const std::optional<double>& v) { return !v || (std::isfinite(*v) && *v > 0.0); };
  const auto inOpenUnit = [](const std::optional<double>& v) { return !v || (*v >= Settings::kMinTol && *v < 1.0); };
  const auto count = [](const auto& v, long max) { return !v || (*v >= 1 && *v <= max); };
  const auto isOneOf = [](const std::string& s, std::initializer_list<const char*> names) {
    for (const char* n : names)
      if (s == n) return true;
    return false;
  };
  const auto solverOk = [&](const std::string& s) { return isOneOf(s, {"proposed", "conventional", "partitioned"}); };
  const auto orderOk = [&](const std::string& s) { return isOneOf(s, {"natural", "sloan", "rcm", "shuffled"}); };
  // every file named is a path, never an empty word (fuzz/findings/cli_options/check-empty-model-path)
  require(o.command == Command::gen || !o.modelPath().empty(), "an empty model, result or study path");
  const std::string* out = o.command == Command::run       ? &o.run.out
                           : o.command == Command::statics ? &o.statics.out
                           : o.command == Command::matrix  ? &o.matrix.out
                           : o.command == Command::pattern ? &o.pattern.out
                           : o.command == Command::plot    ? &o.plot.out
                           : o.command == Command::animate ? &o.animate.out
                           : o.command == Command::sweep   ? &o.sweep.out
                                                           : nullptr;
  require(!out || !out->empty(), "an empty output path");
  require(o.command != Command::animate || !o.animate.csv.empty(), "animate: an empty result path");
  switch (o.command) {
    case Command::run: {
      const RunArgs& a = o.run;
      require(finitePositive(a.t_end) && finitePositive(a.report_step), "run: --t-end or --report-step not positive");
      require(inOpenUnit(a.tol) && inOpenUnit(a.nr_tol), "run: --tol or --nr-tol outside [100 eps, 1)");
      require(count(a.partition, kMaxPartition) && count(a.threads, kMaxThreads) && count(a.max_steps, kMaxSteps),
              "run: a count option out of range");
      require(!a.solver || solverOk(*a.solver), "run: --solver " + a.solver.value_or(""));
      require(!a.ordering || orderOk(*a.ordering), "run: --order " + a.ordering.value_or(""));
      require(isOneOf(a.redundant, {"remove", "error"}), "run: --redundant " + a.redundant);
      break;
    }
    case Command::statics:
      require(isOneOf(o.statics.redundant, {"remove", "error"}), "statics: --redundant " + o.statics.redundant);
      break;
    case Command::matrix: require(orderOk(o.matrix.order), "matrix: --order " + o.matrix.order); break;
    case Command::pattern:
      require(orderOk(o.pattern.order), "pattern: --order " + o.pattern.order);
      require(o.pattern.cell == 0 || (o.pattern.cell >= 1 && o.pattern.cell <= kMaxCell), "pattern: --cell out of range");
      break;
    case Command::check: break;
    case Command::sweep:
      require(!o.sweep.out.empty() && o.sweep.jobs >= 1 && o.sweep.jobs <= kMaxJobs, "sweep: no -o or --jobs out of range");
      break;
    case Command::plot:
      require(!o.plot.y.empty() && !o.plot.out.empty(), "plot: no --y or no -o");
      require(o.plot.width >= 100 && o.plot.width <= 8192 && o.plot.height >= 100 && o.plot.height <= 8192,
              "plot: --width or --height out of range");
      break;
    case Command::animate: require(!o.animate.out.empty(), "animate: no -o"); break;
    case Command::gen:
      require(isOneOf(o.gen.kind, {"chain", "springchain", "fourbar", "chain6-split", "ladder", "spatial-chain"}),
              "gen: kind " + o.gen.kind);
      require(o.gen.n >= 1 && o.gen.n <= kMaxGenN, "gen: N out of range");
      break;
    case Command::bench: {
      const BenchArgs& b = o.bench;
      require(solverOk(b.solver) && orderOk(b.order), "bench: --solver or --order");
      require(b.evals >= 1 && b.evals <= kMaxEvals && count(b.partition, kMaxPartition) && count(b.threads, kMaxThreads),
              "bench: a count option out of range");
      break;
    }
    case Command::none: break;
  }
  return Verdict::accepted;
}

}  // namespace skymbd::fuzz
