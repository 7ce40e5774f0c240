#include "io/ladder.hpp"

#include "io/rods.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace skymbd::io {

Model makeLadder(int links, int rung_every) {
  if (links < 1 || rung_every < 1) throw std::invalid_argument("makeLadder: links and rung_every must be positive");
  Model m;
  m.name = std::string("ladder") + std::to_string(links);
  auto nodeA = [](int k) { return Vec2(k, 0.1 * std::sin(0.7 * k)); };
  auto nodeB = [](int k) { return Vec2(k + 0.05 * std::cos(1.1 * k), -1.0 + 0.1 * std::cos(1.3 * k)); };
  auto addRod = [&](const std::string& name, const Vec2& p, const Vec2& q) {
    const double L = (q - p).norm();
    m.bodies.push_back(uniformRod(name, p, q, L));
    return std::pair<int, double>(static_cast<int>(m.bodies.size()) - 1, L);
  };
  auto pin = [&](const std::string& name, int bi, Vec2 pi, int bj, Vec2 pj) {
    m.joints.push_back(revoluteJoint(name, bi, pi, bj, pj));
  };
  std::vector<std::pair<int, double>> railA, railB;
  for (int k = 0; k < links; ++k) {
    railA.push_back(addRod(std::string("a") + std::to_string(k + 1), nodeA(k), nodeA(k + 1)));
    railB.push_back(addRod(std::string("b") + std::to_string(k + 1), nodeB(k), nodeB(k + 1)));
  }
  pin("A0", kGround, nodeA(0), railA[0].first, Vec2(-railA[0].second / 2, 0));
  pin("B0", kGround, nodeB(0), railB[0].first, Vec2(-railB[0].second / 2, 0));
  for (int k = 1; k < links; ++k) {
    pin(std::string("A") + std::to_string(k), railA[k - 1].first, Vec2(railA[k - 1].second / 2, 0), railA[k].first,
        Vec2(-railA[k].second / 2, 0));
    pin(std::string("B") + std::to_string(k), railB[k - 1].first, Vec2(railB[k - 1].second / 2, 0), railB[k].first,
        Vec2(-railB[k].second / 2, 0));
  }
  // rungs from node k of rail A (end of link k) to node k of rail B
  for (int k = rung_every; k <= links; k += rung_every) {
    const auto rung = addRod(std::string("r") + std::to_string(k), nodeA(k), nodeB(k));
    const double h = rung.second / 2;
    pin(std::string("RA") + std::to_string(k), railA[k - 1].first, Vec2(railA[k - 1].second / 2, 0), rung.first, Vec2(-h, 0));
    pin(std::string("RB") + std::to_string(k), railB[k - 1].first, Vec2(railB[k - 1].second / 2, 0), rung.first, Vec2(h, 0));
  }
  return m;
}

}  // namespace skymbd::io
