#include "integrate/butcher.hpp"

#include <cstring>

namespace skymbd::integrate {

namespace {

// Runge–Kutta–Fehlberg 4(5) (Fehlberg 1969), the 5th-order solution propagated
constexpr ButcherTable kRkf45{
    "rkf45", 6, 5, 4, false, false,
    {0.0, 1.0 / 4, 3.0 / 8, 12.0 / 13, 1.0, 1.0 / 2, 0.0},
    {{{},
      {1.0 / 4},
      {3.0 / 32, 9.0 / 32},
      {1932.0 / 2197, -7200.0 / 2197, 7296.0 / 2197},
      {439.0 / 216, -8.0, 3680.0 / 513, -845.0 / 4104},
      {-8.0 / 27, 2.0, -3544.0 / 2565, 1859.0 / 4104, -11.0 / 40},
      {}}},
    {16.0 / 135, 0.0, 6656.0 / 12825, 28561.0 / 56430, -9.0 / 50, 2.0 / 55, 0.0},
    // b - b4, b4 = (25/216, 0, 1408/2565, 2197/4104, -1/5, 0)
    {16.0 / 135 - 25.0 / 216, 0.0, 6656.0 / 12825 - 1408.0 / 2565, 28561.0 / 56430 - 2197.0 / 4104, -9.0 / 50 + 1.0 / 5,
     2.0 / 55, 0.0},
    nullptr, 0};

// Dormand–Prince 5(4) (Dormand & Prince 1980; Hairer, Nørsett & Wanner, Table II.5.2)
constexpr std::array<double, kMaxStages> kDopriB{35.0 / 384, 0.0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84, 0.0};

// Hairer's 4th-order continuous extension of DOPRI5 (dopri5.f, CONTD5): with ydiff = h sum b k,
//   y(theta) = y + theta ydiff + theta (1 - theta) (h k1 - ydiff)
//            + theta^2 (1 - theta) (2 ydiff - h k1 - h k7) + theta^2 (1 - theta)^2 h sum d k
void dopriDense(double th, double* w) {
  constexpr std::array<double, kMaxStages> d{-12715105075.0 / 11282082432.0, 0.0, 87487479700.0 / 32700410799.0,
                                             -10690763975.0 / 1880347072.0,  701980252875.0 / 199316789632.0,
                                             -1453857185.0 / 822651844.0,    69997945.0 / 29380423.0};
  const double s1 = 1.0 - th;
  const double p1 = th * s1, p2 = th * th * s1, p3 = th * th * s1 * s1;
  for (int j = 0; j < kMaxStages; ++j) {
    const double first = j == 0 ? 1.0 : 0.0, last = j == 6 ? 1.0 : 0.0;
    w[j] = th * kDopriB[j] + p1 * (first - kDopriB[j]) + p2 * (2.0 * kDopriB[j] - first - last) + p3 * d[j];
  }
}

constexpr ButcherTable kDopri5{
    "dopri5", 7, 5, 4, true, true,
    {0.0, 1.0 / 5, 3.0 / 10, 4.0 / 5, 8.0 / 9, 1.0, 1.0},
    {{{},
      {1.0 / 5},
      {3.0 / 40, 9.0 / 40},
      {44.0 / 45, -56.0 / 15, 32.0 / 9},
      {19372.0 / 6561, -25360.0 / 2187, 64448.0 / 6561, -212.0 / 729},
      {9017.0 / 3168, -355.0 / 33, 46732.0 / 5247, 49.0 / 176, -5103.0 / 18656},
      kDopriB}},
    kDopriB,
    {71.0 / 57600, 0.0, -71.0 / 16695, 71.0 / 1920, -17253.0 / 339200, 22.0 / 525, -1.0 / 40},
    dopriDense, 4};

// Tsitouras 5(4) (Ch. Tsitouras, Runge–Kutta pairs of order 5(4) satisfying only the first
// column simplifying assumption, Comput. Math. Appl. 62 (2011) 770-775): FSAL, 7 stages as
// dopri5, with smaller error coefficients; the paper's coefficients to 16 digits and its
// 4th-order continuous extension, b_j(theta) = theta (r_j1 + theta (r_j2 + theta (r_j3 + theta r_j4)))
constexpr std::array<double, kMaxStages> kTsitB{0.09646076681806523, 0.01, 0.4798896504144996, 1.379008574103742,
                                                -3.290069515436081, 2.324710524099774, 0.0};

void tsitDense(double th, double* w) {
  constexpr double r[kMaxStages][4] = {{1.0, -2.763706197274826, 2.9132554618219126, -1.0530884977290216},
                                       {0.0, 0.1317, -0.2234, 0.1017},
                                       {0.0, 3.930296236894751, -5.941033872131505, 2.490627285651252793},
                                       {0.0, -12.411077166933676, 30.33818863028232, -16.54810288924490272},
                                       {0.0, 37.50931341651104, -88.1789048947664, 47.37952196281928122},
                                       {0.0, -27.89652628919729, 65.09189467479368, -34.87065786149660974},
                                       {0.0, 1.5, -4.0, 2.5}};
  for (int j = 0; j < kMaxStages; ++j) w[j] = th * (r[j][0] + th * (r[j][1] + th * (r[j][2] + th * r[j][3])));
}

constexpr ButcherTable kTsit5{
    "tsit5", 7, 5, 4, true, true,
    {0.0, 0.161, 0.327, 0.9, 0.9800255409045097, 1.0, 1.0},
    {{{},
      {0.161},
      {-0.008480655492356992, 0.3354806554923570},
      {2.897153057105495, -6.359448489975075, 4.362295432869581},
      {5.32586482843926, -11.74888356406283, 7.495539342889836, -0.09249506636175525},
      {5.86145544294642, -12.92096931784711, 8.159367898576159, -0.07158497328140100, -0.02826905039406838},
      kTsitB}},
    kTsitB,
    // b - b_embedded
    {0.09646076681806523 - 0.09824077787029123, 0.01 - 0.010816434459657, 0.4798896504144996 - 0.4720087724042376,
     1.379008574103742 - 1.5237195812770048, -3.290069515436081 + 3.872426680888636,
     2.324710524099774 - 2.7827926300289607, 1.0 / 66.0},
    tsitDense, 4};

// Bogacki–Shampine 3(2) (1989), FSAL; cubic Hermite output from y, f at both ends
constexpr std::array<double, kMaxStages> kBsB{2.0 / 9, 1.0 / 3, 4.0 / 9, 0.0, 0.0, 0.0, 0.0};

void hermiteDense4(double th, double* w) {  // 4 stages, the last f at the end
  const double h00b = th * th * (3.0 - 2.0 * th), h10 = th * (1.0 - th) * (1.0 - th), h11 = th * th * (th - 1.0);
  for (int j = 0; j < 4; ++j) w[j] = h00b * kBsB[j];
  w[0] += h10;
  w[3] += h11;
}

constexpr ButcherTable kBs32{
    "bs32", 4, 3, 2, true, true,
    {0.0, 1.0 / 2, 3.0 / 4, 1.0, 0.0, 0.0, 0.0},
    {{{}, {1.0 / 2}, {0.0, 3.0 / 4}, {2.0 / 9, 1.0 / 3, 4.0 / 9}, {}, {}, {}}},
    kBsB,
    // b - b2, b2 = (7/24, 1/4, 1/3, 1/8)
    {2.0 / 9 - 7.0 / 24, 1.0 / 3 - 1.0 / 4, 4.0 / 9 - 1.0 / 3, -1.0 / 8, 0.0, 0.0, 0.0},
    hermiteDense4, 3};

// the classical Runge–Kutta method: fixed steps only
constexpr ButcherTable kRk4{
    "rk4", 4, 4, 0, false, false,
    {0.0, 1.0 / 2, 1.0 / 2, 1.0, 0.0, 0.0, 0.0},
    {{{}, {1.0 / 2}, {0.0, 1.0 / 2}, {0.0, 0.0, 1.0}, {}, {}, {}}},
    {1.0 / 6, 1.0 / 3, 1.0 / 3, 1.0 / 6, 0.0, 0.0, 0.0},
    {},
    nullptr, 0};

constexpr const ButcherTable* kTables[] = {&kRkf45, &kDopri5, &kTsit5, &kBs32, &kRk4};

// the tables' own consistency, at compile time: row sums of a equal c, the weights sum to 1,
// the error weights to 0
constexpr bool consistent(const ButcherTable& t) {
  auto near = [](double x, double y) { return (x - y < 1e-15) && (y - x < 1e-15); };
  double sb = 0.0, se = 0.0;
  for (int i = 0; i < t.stages; ++i) {
    double s = 0.0;
    for (int j = 0; j < i; ++j) s += t.a[i][j];
    if (!near(s, t.c[i])) return false;
    sb += t.b[i];
    se += t.e[i];
  }
  return near(sb, 1.0) && near(se, 0.0);
}
static_assert(consistent(kRkf45) && consistent(kDopri5) && consistent(kTsit5) && consistent(kBs32) && consistent(kRk4));

}  // namespace

const ButcherTable* butcherTable(const char* name) {
  for (const ButcherTable* t : kTables)
    if (std::strcmp(t->name, name) == 0) return t;
  return nullptr;
}

}  // namespace skymbd::integrate
