#include "cli/pattern.hpp"

#include "analysis/simulation.hpp"
#include "cli/run_setup.hpp"
#include "io/model_io.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <utility>

namespace skymbd::cli {

void assembleInitialMatrix(const System& sys, ProposedSolver& solver) {
  // the state is assembled in Sloan order whatever the order asked for: a poor order only
  // changes C's envelope, and factorising a wide envelope in every Newton step would be slow
  ProposedSolver sloan("sloan");
  sloan.analyze(sys);
  SimulationOptions so;
  Simulation sim(sys, sloan, so);
  std::vector<double> q, qd;
  sys.initialState(q, qd);
  sim.assemble(0.0, q, qd);
  Evaluation ev = sys.makeEvaluation();
  sys.evaluate(0.0, q.data(), qd.data(), System::kJacobian, ev);
  solver.assemble(sys, ev);
}

namespace {

struct Rgb {
  unsigned char r, g, b;
};
constexpr Rgb kWhite{255, 255, 255};
constexpr Rgb kEnvelope{220, 233, 247};  // inside the skyline, zero
constexpr Rgb kNonzero{33, 66, 138};
constexpr Rgb kCoupledZero{150, 175, 215};  // in a coupled block, zero at this state
constexpr Rgb kSkyline{208, 28, 28};
constexpr Rgb kBlockLine{175, 175, 175};
constexpr Rgb kFrame{64, 64, 64};

class Canvas {
 public:
  explicit Canvas(int side) {
    img_.width = img_.height = side;
    img_.rgb.assign(static_cast<std::size_t>(side) * static_cast<std::size_t>(side) * 3, 255);
  }
  // fills [x0, x1) x [y0, y1), clipped to the image
  void fill(int x0, int y0, int x1, int y1, Rgb c) {
    x0 = std::max(x0, 0);
    y0 = std::max(y0, 0);
    x1 = std::min(x1, img_.width);
    y1 = std::min(y1, img_.height);
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        unsigned char* p = &img_.rgb[3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(img_.width) +
                                          static_cast<std::size_t>(x))];
        p[0] = c.r;
        p[1] = c.g;
        p[2] = c.b;
      }
  }
  Image take() { return std::move(img_); }

 private:
  Image img_;
};

}  // namespace

// squares per side of the picture of an n x n matrix (at most 2048: larger matrices share squares)
int squaresPerSide(int n, int& per) {
  per = std::max(1, (n + 2047) / 2048);  // entries per square, each way
  return (n + per - 1) / per;
}
// pixels per side of the picture, with its padding
long imageSide(int n, int cell) {
  int per = 1;
  return static_cast<long>(squaresPerSide(n, per)) * cell + 2L * std::max(8, cell);
}
constexpr long kMaxImageSide = 8192;

Image drawPattern(const linalg::SkylineMatrix& C, const BlockPattern& blocks, int cell) {
  const int n = C.size();
  int per = 1;
  const int m = squaresPerSide(n, per);
  const int pad = std::max(8, cell);
  const int side = static_cast<int>(imageSide(n, cell));
  const int line = std::clamp(cell / 6, 2, 6);  // skyline thickness
  Canvas cv(side);

  // per square: inside the envelope (either triangle), in a coupled block, holding a nonzero
  std::vector<unsigned char> env(static_cast<std::size_t>(m) * static_cast<std::size_t>(m), 0);
  std::vector<unsigned char> nz(env.size(), 0), coupled(env.size(), 0);
  const auto at = [m](int I, int J) { return static_cast<std::size_t>(I) * static_cast<std::size_t>(m) + J; };
  for (const auto& [a, b] : blocks.coupled)
    for (int i = blocks.start[a]; i < blocks.start[a + 1]; ++i)
      for (int j = blocks.start[b]; j < blocks.start[b + 1]; ++j)
        coupled[at(i / per, j / per)] = coupled[at(j / per, i / per)] = 1;
  for (int i = 0; i < n; ++i)
    for (int j = C.firstCol(i); j <= i; ++j) {
      const int I = i / per, J = j / per;
      env[at(I, J)] = env[at(J, I)] = 1;
      if (C.at(i, j) != 0.0) nz[at(I, J)] = nz[at(J, I)] = 1;
    }
  const auto x0 = [&](int J) { return pad + J * cell; };

  cv.fill(0, 0, side, side, kWhite);
  for (int I = 0; I < m; ++I)
    for (int J = 0; J < m; ++J)
      if (env[at(I, J)]) cv.fill(x0(J), x0(I), x0(J + 1), x0(I + 1), kEnvelope);
  if (per == 1 && cell >= 10)  // block lines would crowd smaller squares
    for (int r : blocks.start)
      if (r > 0 && r < n) {
        cv.fill(x0(0), x0(r), x0(m), x0(r) + 1, kBlockLine);
        cv.fill(x0(r), x0(0), x0(r) + 1, x0(m), kBlockLine);
      }
  const int gap = cell >= 6 ? std::max(1, cell / 8) : 0;  // keeps neighbouring squares apart
  for (int I = 0; I < m; ++I)
    for (int J = 0; J < m; ++J)
      if (nz[at(I, J)] || coupled[at(I, J)])
        cv.fill(x0(J) + gap, x0(I) + gap, x0(J + 1) - gap, x0(I + 1) - gap, nz[at(I, J)] ? kNonzero : kCoupledZero);
  // thin frame of the matrix
  cv.fill(x0(0) - 1, x0(0) - 1, x0(m) + 1, x0(0), kFrame);
  cv.fill(x0(0) - 1, x0(m), x0(m) + 1, x0(m) + 1, kFrame);
  cv.fill(x0(0) - 1, x0(0) - 1, x0(0), x0(m) + 1, kFrame);
  cv.fill(x0(m), x0(0) - 1, x0(m) + 1, x0(m) + 1, kFrame);
  // the skyline: every edge between a square inside and one outside the envelope (or the border)
  const auto inside = [&](int I, int J) { return I >= 0 && J >= 0 && I < m && J < m && env[at(I, J)]; };
  const int h0 = line / 2, h1 = line - line / 2;
  for (int I = 0; I < m; ++I)
    for (int J = 0; J < m; ++J) {
      if (!env[at(I, J)]) continue;
      if (!inside(I - 1, J)) cv.fill(x0(J) - h0, x0(I) - h0, x0(J + 1) + h1, x0(I) + h1, kSkyline);
      if (!inside(I + 1, J)) cv.fill(x0(J) - h0, x0(I + 1) - h0, x0(J + 1) + h1, x0(I + 1) + h1, kSkyline);
      if (!inside(I, J - 1)) cv.fill(x0(J) - h0, x0(I) - h0, x0(J) + h1, x0(I + 1) + h1, kSkyline);
      if (!inside(I, J + 1)) cv.fill(x0(J + 1) - h0, x0(I) - h0, x0(J + 1) + h1, x0(I + 1) + h1, kSkyline);
    }
  return cv.take();
}

int cmdPattern(const PatternArgs& a) {
  const Model model = readModelFor(a.model);
  refuseOverwritingModel(a.model, a.out);
  const System sys(model);
  ProposedSolver solver(a.order);
  solver.analyze(sys);
  assembleInitialMatrix(sys, solver);
  const linalg::SkylineMatrix& C = solver.matrix();
  const int n = C.size();
  if (n == 0) throw std::invalid_argument(a.model + ": the model has no constraints, C is empty");

  // a block per joint in the solver's order; blocks of two joints at one body are coupled (Eq. 19)
  BlockPattern blocks;
  std::vector<int> position(static_cast<std::size_t>(sys.numJoints()));
  std::string names;
  int row = 0, listed = 0;
  for (const int j : solver.jointOrder()) {
    position[static_cast<std::size_t>(j)] = static_cast<int>(blocks.start.size());
    blocks.coupled.emplace_back(position[static_cast<std::size_t>(j)], position[static_cast<std::size_t>(j)]);
    blocks.start.push_back(row);
    row += sys.jointRows(j);
    if (++listed <= 64) names += " " + model.constraintName(j);
  }
  blocks.start.push_back(row);
  if (listed > 64) names += " ... (" + std::to_string(listed) + " joints)";
  const auto block_of_end = [&](int e) {
    return position[static_cast<std::size_t>(sys.ends()[static_cast<std::size_t>(e)].joint)];
  };
  for (int b = 0; b < sys.numBodies(); ++b) {
    const std::span<const int> e = sys.bodyEnds(b);
    for (std::size_t u = 0; u < e.size(); ++u)
      for (std::size_t v = 0; v < u; ++v) blocks.coupled.emplace_back(block_of_end(e[u]), block_of_end(e[v]));
  }
  const int cell = a.cell > 0 ? a.cell : std::clamp(720 / n, 1, 48);
  if (imageSide(n, cell) > kMaxImageSide) {
    int c = cell;
    while (c > 1 && imageSide(n, c) > kMaxImageSide) --c;
    throw std::invalid_argument("--cell " + std::to_string(cell) + " makes a " + std::to_string(imageSide(n, cell)) +
                                "-pixel image of C (" + std::to_string(n) + " rows); at most " +
                                std::to_string(kMaxImageSide) + " pixels a side: use --cell " + std::to_string(c) +
                                " or less");
  }
  const Image img = drawPattern(C, blocks, cell);
  try {
    output::writePng(a.out, img);
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(e.what());
  }
  std::size_t nnz = 0;
  for (int i = 0; i < n; ++i)
    for (int j = C.firstCol(i); j <= i; ++j) nnz += C.at(i, j) != 0.0;
  std::printf("C: %d x %d, profile %zu, bandwidth %d, nonzeros %zu (lower triangle), order %s -> %s (%d x %d pixels)\n",
              n, n, C.profile(), C.bandwidth(), nnz, a.order.c_str(), a.out.c_str(), img.width, img.height);
  std::printf("joint order:%s\n", names.c_str());
  return 0;
}

}  // namespace skymbd::cli
