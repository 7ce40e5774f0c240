#include "linalg/ordering.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <queue>
#include <random>
#include <stdexcept>
#include <string>

namespace skymbd::linalg {

Graph Graph::fromEdges(int n, const std::vector<std::pair<int, int>>& edges) {
  // compressed rows by counting (no list per node: a million joints were two million mallocs),
  // then each node's neighbours sorted and made unique in place
  if (n < 0) throw std::invalid_argument("Graph::fromEdges: negative node count");
  Graph g;
  g.start.assign(static_cast<std::size_t>(n) + 1, 0);
  for (auto [a, b] : edges) {
    if (a == b) continue;
    if (a < 0 || b < 0 || a >= n || b >= n) throw std::invalid_argument("Graph::fromEdges: node out of range");
    ++g.start[static_cast<std::size_t>(a) + 1];
    ++g.start[static_cast<std::size_t>(b) + 1];
  }
  for (std::size_t v = 0; v < static_cast<std::size_t>(n); ++v) g.start[v + 1] += g.start[v];
  g.adj.resize(static_cast<std::size_t>(g.start[static_cast<std::size_t>(n)]));
  {
    std::vector<int> next(g.start.begin(), g.start.end() - 1);
    for (auto [a, b] : edges) {
      if (a == b) continue;
      g.adj[static_cast<std::size_t>(next[static_cast<std::size_t>(a)]++)] = b;
      g.adj[static_cast<std::size_t>(next[static_cast<std::size_t>(b)]++)] = a;
    }
  }
  int out = 0;
  for (std::size_t v = 0; v < static_cast<std::size_t>(n); ++v) {
    const auto first = g.adj.begin() + g.start[v], last = g.adj.begin() + g.start[v + 1];
    std::sort(first, last);
    const auto end = std::unique(first, last);
    g.start[v] = out;
    out = static_cast<int>(std::copy(first, end, g.adj.begin() + out) - g.adj.begin());
  }
  g.start[static_cast<std::size_t>(n)] = out;
  g.adj.resize(static_cast<std::size_t>(out));
  g.adj.shrink_to_fit();
  return g;
}

Ordering naturalOrdering(const Graph& g) {
  Ordering o(static_cast<std::size_t>(g.size()));
  std::iota(o.begin(), o.end(), 0);
  return o;
}

Ordering shuffledOrdering(const Graph& g, std::uint64_t seed) {
  Ordering o = naturalOrdering(g);
  std::mt19937_64 rng(seed);
  for (std::size_t i = o.size(); i > 1; --i) {
    std::uniform_int_distribution<std::size_t> pick(0, i - 1);
    std::swap(o[i - 1], o[pick(rng)]);
  }
  return o;
}

namespace {

// rooted level structure: BFS distances from root inside its component
struct LevelStructure {
  std::vector<int> nodes;  // in BFS order
  int depth = 0;           // number of levels - 1
  int width = 0;           // largest level
};

// breadth-first distances from the sources (one root, or a set: multi-source) over their
// components; dist is -1 on every node of them on entry (resetLevels restores that)
void buildLevelsFrom(const Graph& g, const int* sources, int n_sources, std::vector<int>& dist, LevelStructure& ls) {
  ls.nodes.clear();
  std::vector<int> count;
  for (int i = 0; i < n_sources; ++i)
    if (dist[sources[i]] < 0) {
      dist[sources[i]] = 0;
      ls.nodes.push_back(sources[i]);
    }
  if (!ls.nodes.empty()) count.push_back(static_cast<int>(ls.nodes.size()));
  for (std::size_t h = 0; h < ls.nodes.size(); ++h) {
    const int u = ls.nodes[h];
    for (int k = g.start[u]; k < g.start[u + 1]; ++k) {
      const int v = g.adj[k];
      if (dist[v] >= 0) continue;
      dist[v] = dist[u] + 1;
      if (static_cast<int>(count.size()) <= dist[v]) count.push_back(0);
      ++count[dist[v]];
      ls.nodes.push_back(v);
    }
  }
  ls.depth = count.empty() ? 0 : static_cast<int>(count.size()) - 1;
  ls.width = count.empty() ? 0 : *std::max_element(count.begin(), count.end());
}

void buildLevels(const Graph& g, int root, std::vector<int>& dist, LevelStructure& ls) {
  buildLevelsFrom(g, &root, 1, dist, ls);
}

void resetLevels(std::vector<int>& dist, const LevelStructure& ls) {
  for (int v : ls.nodes) dist[v] = -1;
}

// Sloan's pseudo-peripheral pair (start s, end e) of the component of seed
std::pair<int, int> pseudoPeripheralPair(const Graph& g, int seed, std::vector<int>& dist) {
  LevelStructure ls, li;
  // start: a node of minimum degree in the component
  buildLevels(g, seed, dist, ls);
  int s = seed;
  for (int v : ls.nodes)
    if (g.degree(v) < g.degree(s)) s = v;
  resetLevels(dist, ls);
  int e = s;
  for (;;) {
    buildLevels(g, s, dist, ls);
    // the last level, by increasing degree, shrunk to its first (m + 2) / 2 nodes
    std::vector<int> last;
    for (int v : ls.nodes)
      if (dist[v] == ls.depth) last.push_back(v);
    resetLevels(dist, ls);
    std::stable_sort(last.begin(), last.end(), [&](int a, int b) { return g.degree(a) < g.degree(b); });
    last.resize((last.size() + 2) / 2);
    int w_e = std::numeric_limits<int>::max();
    bool restart = false;
    e = s;
    for (int i : last) {
      buildLevels(g, i, dist, li);
      resetLevels(dist, li);
      if (li.depth > ls.depth && li.width < w_e) {
        s = i;
        restart = true;
        break;
      }
      if (li.width < w_e) {
        w_e = li.width;
        e = i;
      }
    }
    if (!restart) return {s, e};
  }
}

}  // namespace

Ordering sloanOrdering(const Graph& g) { return sloanOrdering(g, {}); }

Ordering sloanOrdering(const Graph& g, const std::vector<int>& end_nodes) {
  constexpr int W1 = 1, W2 = 2;
  const int n = g.size();
  enum : char { inactive, preactive, active, postactive };
  std::vector<int> dist(static_cast<std::size_t>(n), -1);
  std::vector<char> status(static_cast<std::size_t>(n), inactive);
  std::vector<long> prio(static_cast<std::size_t>(n), 0);
  Ordering order;
  order.reserve(static_cast<std::size_t>(n));
  // max-heap on (priority, -node): ties go to the lower node number, deterministically
  using Entry = std::pair<long, int>;
  std::priority_queue<Entry> heap;
  auto push = [&](int v) { heap.emplace(prio[v], -v); };
  LevelStructure ls;
  // the end nodes' components first: distances from the end set, the start node one of
  // minimum degree among the farthest from it
  std::vector<char> is_end(static_cast<std::size_t>(n), 0);
  for (int v : end_nodes) {
    if (v < 0 || v >= n) throw std::invalid_argument("sloanOrdering: end node out of range");
    is_end[v] = 1;
  }
  std::vector<int> seeds;
  for (int v : end_nodes) seeds.push_back(v);
  for (int v = 0; v < n; ++v) seeds.push_back(v);
  for (int seed : seeds) {
    if (status[seed] != inactive) continue;
    int s = seed;
    if (is_end[seed]) {
      // every end node of this component
      buildLevels(g, seed, dist, ls);
      std::vector<int> ends;
      for (int v : ls.nodes)
        if (is_end[v]) ends.push_back(v);
      resetLevels(dist, ls);
      buildLevelsFrom(g, ends.data(), static_cast<int>(ends.size()), dist, ls);
      s = ls.nodes.back();
      for (int v : ls.nodes)
        if (dist[v] == ls.depth && g.degree(v) < g.degree(s)) s = v;
    } else {
      const auto pair = pseudoPeripheralPair(g, seed, dist);
      s = pair.first;
      buildLevels(g, pair.second, dist, ls);
    }
    // priorities from the distance to the end node (set)
    for (int v : ls.nodes) prio[v] = static_cast<long>(W1) * dist[v] - static_cast<long>(W2) * (g.degree(v) + 1);
    resetLevels(dist, ls);
    status[s] = preactive;
    push(s);
    while (!heap.empty()) {
      const auto [p, neg] = heap.top();
      heap.pop();
      const int i = -neg;
      if (status[i] == postactive || p != prio[i]) continue;  // stale entry
      if (status[i] == preactive) {
        for (int k = g.start[i]; k < g.start[i + 1]; ++k) {
          const int j = g.adj[k];
          prio[j] += W2;
          if (status[j] == inactive) status[j] = preactive;
          if (status[j] != postactive) push(j);
        }
      }
      order.push_back(i);
      status[i] = postactive;
      for (int k = g.start[i]; k < g.start[i + 1]; ++k) {
        const int j = g.adj[k];
        if (status[j] != preactive) continue;
        status[j] = active;
        prio[j] += W2;
        push(j);
        for (int m = g.start[j]; m < g.start[j + 1]; ++m) {
          const int w = g.adj[m];
          if (status[w] == postactive) continue;
          prio[w] += W2;
          if (status[w] == inactive) status[w] = preactive;
          push(w);
        }
      }
    }
  }
  return order;
}

Ordering rcmOrdering(const Graph& g) {
  const int n = g.size();
  std::vector<int> dist(static_cast<std::size_t>(n), -1);
  std::vector<char> seen(static_cast<std::size_t>(n), 0);
  Ordering order;
  order.reserve(static_cast<std::size_t>(n));
  std::vector<int> nb;
  for (int seed = 0; seed < n; ++seed) {
    if (seen[seed]) continue;
    const int s = pseudoPeripheralPair(g, seed, dist).first;
    std::size_t head = order.size();
    order.push_back(s);
    seen[s] = 1;
    for (; head < order.size(); ++head) {
      const int u = order[head];
      nb.clear();
      for (int k = g.start[u]; k < g.start[u + 1]; ++k)
        if (!seen[g.adj[k]]) nb.push_back(g.adj[k]);
      std::stable_sort(nb.begin(), nb.end(), [&](int a, int b) { return g.degree(a) < g.degree(b); });
      for (int v : nb) {
        seen[v] = 1;
        order.push_back(v);
      }
    }
  }
  std::reverse(order.begin(), order.end());
  return order;
}

Ordering withNodesLast(const Graph& g, const Ordering& order, const std::vector<char>& last,
                       const std::vector<int>& block_size) {
  if (static_cast<int>(last.size()) != g.size() || static_cast<int>(order.size()) != g.size())
    throw std::invalid_argument("withNodesLast: order and marks must have one entry per node");
  auto moved = [&](bool reversed) {
    Ordering o(order);
    if (reversed) std::reverse(o.begin(), o.end());
    std::stable_partition(o.begin(), o.end(), [&](int v) { return !last[v]; });
    return o;
  };
  Ordering fwd = moved(false), rev = moved(true);
  return envelopeProfile(envelopeFirstColumns(g, rev, block_size)) <
                 envelopeProfile(envelopeFirstColumns(g, fwd, block_size))
             ? rev
             : fwd;
}

Ordering orderingByName(std::string_view name, const Graph& g) {
  if (name == "natural") return naturalOrdering(g);
  if (name == "sloan") return sloanOrdering(g);
  if (name == "rcm") return rcmOrdering(g);
  if (name == "shuffled") return shuffledOrdering(g, 20261212);
  throw std::invalid_argument("unknown ordering '" + std::string(name) + "' (natural, sloan, rcm, shuffled)");
}

std::vector<int> envelopeFirstColumns(const Graph& g, const Ordering& order, const std::vector<int>& block_size) {
  const int n = g.size();
  std::vector<int> position(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) position[order[k]] = k;
  std::vector<int> row0(static_cast<std::size_t>(n) + 1, 0);  // first row of the node at each position
  for (int k = 0; k < n; ++k) row0[k + 1] = row0[k] + block_size[order[k]];
  std::vector<int> first;
  first.reserve(static_cast<std::size_t>(row0[n]));
  for (int k = 0; k < n; ++k) {
    const int v = order[k];
    int lowest = k;
    for (int e = g.start[v]; e < g.start[v + 1]; ++e) lowest = std::min(lowest, position[g.adj[e]]);
    for (int r = 0; r < block_size[v]; ++r) first.push_back(row0[lowest]);
  }
  return first;
}

std::size_t envelopeProfile(const std::vector<int>& first_col) {
  std::size_t p = 0;
  for (std::size_t i = 0; i < first_col.size(); ++i) p += i - static_cast<std::size_t>(first_col[i]) + 1;
  return p;
}

}  // namespace skymbd::linalg
