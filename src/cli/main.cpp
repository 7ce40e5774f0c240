// skymbd command line: run, matrix, gen, bench.
// Exit codes: 0 success, 1 usage error, 2 bad model file or option value, 3 the analysis failed.
#include "analysis/simulation.hpp"
#include "io/model_io.hpp"
#include "linalg/ordering.hpp"
#include "output/csv_writer.hpp"
#include "output/matrix_market.hpp"

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <optional>

namespace {

using namespace skymbd;

constexpr int kExitBadInput = 2;
constexpr int kExitFailed = 3;

struct RunArgs {
  std::string model, out;
  std::optional<std::string> solver, ordering;
  std::optional<double> t_end, report_step, tol, nr_tol;
  std::optional<long> max_steps;
  bool quiet = false;
};

void applyOverrides(Model& m, const RunArgs& a) {
  if (a.solver) m.settings.solver = *a.solver;
  if (a.ordering) m.settings.ordering = *a.ordering;
  if (a.t_end) m.settings.t_end = *a.t_end;
  if (a.report_step) m.settings.report_step = *a.report_step;
  if (a.tol) m.settings.tol = *a.tol;
  if (a.nr_tol) m.settings.nr_tol = *a.nr_tol;
  if (a.max_steps) m.settings.max_steps = *a.max_steps;
  m.validate();
}

int cmdRun(const RunArgs& a) {
  Model model = io::readModelFile(a.model);
  applyOverrides(model, a);
  const System sys(model);
  auto solver = makeLinearSolver(model.settings.solver, model.settings.ordering);
  solver->analyze(sys);
  Simulation sim(sys, *solver, SimulationOptions::fromSettings(model.settings));
  output::CsvWriter csv(a.out, model);
  const SimulationResult r = sim.run([&](double t, const double* q, const double* qd, const double* qdd, const double*) {
    csv.row(t, q, qd, qdd);
    return true;
  });
  if (!a.quiet || !r.ok) {
    std::printf("model %s: %d bodies, %d joints, nc = %d, solver %s (matrix %d x %d)\n", model.name.c_str(),
                sys.numBodies(), sys.numJoints(), sys.nc(), solver->name().c_str(), solver->matrixSize(),
                solver->matrixSize());
    std::printf("steps %ld accepted, %ld rejected, %ld failed, %ld evaluations; wall %.3f s\n", r.stats.steps,
                r.stats.rejected, r.stats.failed, r.stats.rhs_evals, r.wall_seconds);
    std::printf("largest constraint residual %.3e (position), %.3e (velocity); energy change %.3e of %.6g\n",
                r.max_position_residual, r.max_velocity_residual, r.max_energy_change, r.energy_initial);
    std::printf("wrote %d rows to %s\n", csv.rows(), a.out.c_str());
  }
  if (!r.ok) {
    std::fprintf(stderr, "skymbd: %s: %s\n", a.model.c_str(), r.error.c_str());
    return kExitFailed;
  }
  return 0;
}

int cmdMatrix(const std::string& path, const std::string& out, const std::string& order) {
  Model model = io::readModelFile(path);
  const System sys(model);
  ProposedSolver solver(order);
  solver.analyze(sys);
  SimulationOptions so;
  Simulation sim(sys, solver, so);
  std::vector<double> q, qd;
  sys.initialState(q, qd);
  sim.assemble(0.0, q, qd);
  Evaluation ev = sys.makeEvaluation();
  sys.evaluate(0.0, q.data(), qd.data(), System::kJacobian, ev);
  solver.assemble(sys, ev);
  const auto& C = solver.matrix();
  output::writeMatrixMarket(out, C, "C = Phi_q M^-1 Phi_q^T of " + model.name + ", joint order " + order);
  std::printf("C: %d x %d, profile %zu, bandwidth %d, order %s -> %s\n", C.size(), C.size(), C.profile(),
              C.bandwidth(), order.c_str(), out.c_str());
  return 0;
}

int cmdBench(const std::string& path, const std::string& solver_name, const std::string& order, long evals) {
  Model model = io::readModelFile(path);
  const System sys(model);
  auto solver = makeLinearSolver(solver_name, order);
  solver->analyze(sys);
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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"skymbd: dynamic analysis of planar constrained multibody systems\n"
               "(Cartesian coordinates, local parametrization, skyline solver)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "skymbd 0.1");

  RunArgs ra;
  auto* run = app.add_subcommand("run", "simulate a model with RKF45 and write the report times as CSV");
  run->add_option("model", ra.model, "model file (YAML, see docs/model-format.md)")->required();
  run->add_option("-o,--output", ra.out, "result CSV: t, then per body x,y,phi,vx,vy,w,ax,ay,alpha")->required();
  run->add_option("--solver", ra.solver, "linear solver: proposed (default) or conventional");
  run->add_option("--order", ra.ordering, "joint ordering of the proposed solver: sloan (default), natural, rcm, shuffled");
  run->add_option("--t-end", ra.t_end, "end time [s] (default 5 or the model's)");
  run->add_option("--report-step", ra.report_step, "report interval [s] (default 0.05 or the model's)");
  run->add_option("--tol", ra.tol, "RKF45 error tolerance (default 1e-4)");
  run->add_option("--nr-tol", ra.nr_tol, "Newton-Raphson tolerance of the position projection (default 1e-3)");
  run->add_option("--max-steps", ra.max_steps, "stop after this many steps (default 1e7)");
  run->add_flag("-q,--quiet", ra.quiet, "print nothing on success");

  std::string mpath, mout, morder = "sloan";
  auto* matrix = app.add_subcommand("matrix", "write C = Phi_q M^-1 Phi_q^T at the initial state (Matrix Market)");
  matrix->add_option("model", mpath, "model file")->required();
  matrix->add_option("-o,--output", mout, "Matrix Market file")->required();
  matrix->add_option("--order", morder, "joint ordering: natural, sloan, rcm, shuffled")
      ->check(CLI::IsMember({"natural", "sloan", "rcm", "shuffled"}));

  std::string gkind;
  int gn = 7;
  auto* gen = app.add_subcommand("gen", "print a canonical mechanism as a model file");
  gen->add_option("kind", gkind, "chain or fourbar")->required()->check(CLI::IsMember({"chain", "fourbar"}));
  gen->add_option("N", gn, "number of links (chain)")->check(CLI::PositiveNumber);

  std::string bpath, bsolver = "proposed", border = "sloan";
  long bevals = 1000;
  auto* bench = app.add_subcommand("bench", "time one acceleration analysis: prints us_per_eval");
  bench->add_option("model", bpath, "model file")->required();
  bench->add_option("--solver", bsolver, "proposed or conventional")->check(CLI::IsMember({"proposed", "conventional"}));
  bench->add_option("--order", border, "joint ordering of the proposed solver")
      ->check(CLI::IsMember({"natural", "sloan", "rcm", "shuffled"}));
  bench->add_option("--evals", bevals, "number of evaluations timed")->check(CLI::PositiveNumber);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (*run) return cmdRun(ra);
    if (*matrix) return cmdMatrix(mpath, mout, morder);
    if (*gen) {
      std::cout << io::writeModelYaml(gkind == "chain" ? io::makeChain(gn) : io::makeFourbar());
      return 0;
    }
    if (*bench) return cmdBench(bpath, bsolver, border, bevals);
  } catch (const ModelError& e) {
    std::fprintf(stderr, "skymbd: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "skymbd: %s\n", e.what());
    return kExitBadInput;
  } catch (const AssemblyError& e) {
    std::fprintf(stderr, "skymbd: %s: %s\n", (*run ? ra.model : *matrix ? mpath : bpath).c_str(), e.what());
    return kExitFailed;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "skymbd: %s\n", e.what());
    return kExitFailed;
  }
  return 0;
}
