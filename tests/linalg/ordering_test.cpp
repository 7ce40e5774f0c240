#include "linalg/ordering.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>
#include <set>
#include <stdexcept>

namespace {

using namespace skymbd::linalg;

// joint graph of chainN: joint k shares link k with joint k+1
Graph chainJointGraph(int n) {
  std::vector<std::pair<int, int>> e;
  for (int k = 0; k + 1 < n; ++k) e.emplace_back(k, k + 1);
  return Graph::fromEdges(n, e);
}

// joint graph of a chain whose joints are numbered in a shuffled order
Graph relabel(const Graph& g, const std::vector<int>& label) {
  std::vector<std::pair<int, int>> e;
  for (int v = 0; v < g.size(); ++v)
    for (int k = g.start[v]; k < g.start[v + 1]; ++k)
      if (v < g.adj[k]) e.emplace_back(label[v], label[g.adj[k]]);
  return Graph::fromEdges(g.size(), e);
}

bool isPermutation(const Ordering& o, int n) {
  std::set<int> s(o.begin(), o.end());
  return static_cast<int>(o.size()) == n && static_cast<int>(s.size()) == n && *s.begin() == 0 && *s.rbegin() == n - 1;
}

std::size_t profileOf(const Graph& g, const Ordering& o, int rows) {
  return envelopeProfile(envelopeFirstColumns(g, o, std::vector<int>(static_cast<std::size_t>(g.size()), rows)));
}

TEST(Ordering, SloanOnShuffledChainIsNoWorseThanNaturalAndFarBetterThanShuffled) {
  for (int n : {7, 16, 64, 512}) {
    const Graph natural = chainJointGraph(n);
    std::vector<int> label(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) label[i] = i;
    std::mt19937_64 rng(99 + n);
    std::shuffle(label.begin(), label.end(), rng);
    const Graph shuffled = relabel(natural, label);
    const std::size_t p_natural = profileOf(natural, naturalOrdering(natural), 2);
    const std::size_t p_shuffled = profileOf(shuffled, naturalOrdering(shuffled), 2);
    const Ordering s = sloanOrdering(shuffled);
    ASSERT_TRUE(isPermutation(s, n));
    const std::size_t p_sloan = profileOf(shuffled, s, 2);
    EXPECT_LE(p_sloan, p_natural) << "N=" << n;
    // a chain in natural order is tridiagonal by blocks: profile 7 per joint minus the first's 4
    EXPECT_EQ(p_natural, static_cast<std::size_t>(3 + 7 * (n - 1)));
    // a random order spreads the envelope over about a third of the matrix; Sloan's stays banded
    if (n >= 16) {
      EXPECT_LT(static_cast<double>(p_sloan) * (n / 8.0), static_cast<double>(p_shuffled)) << "N=" << n;
    }
    std::printf("N=%d profile natural %zu, shuffled %zu, sloan %zu\n", n, p_natural, p_shuffled, p_sloan);
  }
}

TEST(Ordering, EveryOrderingIsAPermutationOnDisconnectedGraphs) {
  // two chains and an isolated node
  std::vector<std::pair<int, int>> e = {{0, 1}, {1, 2}, {4, 5}, {5, 6}, {6, 7}};
  const Graph g = Graph::fromEdges(9, e);
  for (const char* name : {"natural", "sloan", "rcm", "shuffled"}) EXPECT_TRUE(isPermutation(orderingByName(name, g), 9)) << name;
}

TEST(Ordering, SloanReducesTheProfileOfALadder) {
  // two rails of n nodes with rungs every 3 nodes, numbered rail after rail (a poor order)
  const int n = 60;
  std::vector<std::pair<int, int>> e;
  for (int k = 0; k + 1 < n; ++k) {
    e.emplace_back(k, k + 1);
    e.emplace_back(n + k, n + k + 1);
  }
  for (int k = 0; k < n; k += 3) e.emplace_back(k, n + k);
  const Graph g = Graph::fromEdges(2 * n, e);
  const std::size_t p_nat = profileOf(g, naturalOrdering(g), 2);
  const std::size_t p_sloan = profileOf(g, sloanOrdering(g), 2);
  EXPECT_LT(3 * p_sloan, p_nat);
}

// A chain whose marked end joint Sloan numbers first: withNodesLast reverses the order (the
// profile of a chain does not change) instead of hanging that joint behind the rest.
TEST(Ordering, WithNodesLastReversesAChainRatherThanStretchingIt) {
  const int n = 50;
  const Graph g = chainJointGraph(n);
  const std::vector<int> block(n, 2);
  const Ordering natural = naturalOrdering(g);
  std::vector<char> last(n, 0);
  last[0] = 1;  // the head of the natural order
  const Ordering o = withNodesLast(g, natural, last, block);
  ASSERT_TRUE(isPermutation(o, n));
  EXPECT_EQ(o.back(), 0);
  EXPECT_EQ(profileOf(g, o, 2), profileOf(g, natural, 2));
  // both ends marked: both behind the interior, whatever the direction
  last[n - 1] = 1;
  const Ordering both = withNodesLast(g, natural, last, block);
  ASSERT_TRUE(isPermutation(both, n));
  const std::set<int> tail{both[n - 2], both[n - 1]};
  EXPECT_EQ(tail, (std::set<int>{0, n - 1}));
  for (int k = 0; k + 2 < n; ++k) EXPECT_EQ(both[k], k + 1) << "the interior keeps its order";
}

// Sloan run towards a set of end nodes: a chain ending at one end joint is numbered from the
// other end; ending at both ends it is numbered from the middle outwards, banded (no row
// reaches back more than two joints), and finishes at the two ends.
TEST(Ordering, SloanTowardsEndNodesFinishesThere) {
  const int n = 41;
  const Graph g = chainJointGraph(n);
  const Ordering one = sloanOrdering(g, {0});
  ASSERT_TRUE(isPermutation(one, n));
  for (int k = 0; k < n; ++k) EXPECT_EQ(one[k], n - 1 - k);
  const Ordering raw = sloanOrdering(g, {0, n - 1});
  ASSERT_TRUE(isPermutation(raw, n));
  EXPECT_EQ(raw[0], n / 2);
  // the ends among the last three (the degree term may number one end before its neighbour);
  // moved behind the rest, they are the last two and the order stays banded
  std::vector<char> ends(n, 0);
  ends[0] = ends[n - 1] = 1;
  const Ordering both = withNodesLast(g, raw, ends, std::vector<int>(n, 2));
  EXPECT_EQ((std::set<int>{both[n - 2], both[n - 1]}), (std::set<int>{0, n - 1}));
  std::vector<int> pos(n), raw_pos(n);
  for (int k = 0; k < n; ++k) pos[both[k]] = k, raw_pos[raw[k]] = k;
  EXPECT_GE(std::min(raw_pos[0], raw_pos[n - 1]), n - 3);
  for (int v = 0; v + 1 < n; ++v) EXPECT_LE(std::abs(pos[v] - pos[v + 1]), 2) << "joints " << v << ", " << v + 1;
  // a component without end nodes is ordered as by plain Sloan
  const Graph two = Graph::fromEdges(6, {{0, 1}, {1, 2}, {3, 4}, {4, 5}});
  const Ordering o = sloanOrdering(two, {5});
  ASSERT_TRUE(isPermutation(o, 6));
  EXPECT_EQ((Ordering{o[0], o[1], o[2]}), (Ordering{3, 4, 5})) << "the end node's component first, towards it";
  EXPECT_EQ(std::abs(o[3] - o[5]), 2) << "the other component as a path";
  EXPECT_EQ(o[4], 1);
  EXPECT_THROW(sloanOrdering(two, {6}), std::invalid_argument);
  EXPECT_THROW(withNodesLast(two, o, std::vector<char>(5, 0), std::vector<int>(6, 2)), std::invalid_argument);
}

TEST(Ordering, UnknownNameIsRejected) {
  EXPECT_THROW(orderingByName("amd", chainJointGraph(3)), std::invalid_argument);
}

}  // namespace
