// BM_Sloan/ours/<model>:  linalg::sloanOrdering on the joint graph (CSR, built before timing).
// BM_Sloan/boost/<model>: boost::sloan_start_end_vertices + boost::sloan_ordering(g, s, e, ...)
//                         (Boost.Graph 1.74) on the same graph as an adjacency_list<vecS, vecS,
//                         undirectedS> built before timing. Weights W1 = 1, W2 = 2 in both.
// Counter profile = stored entries of the skyline envelope of C (joint blocks of 2 or 3 rows)
// under the resulting order; node_profile = the same with one row per joint.
//
// Working around Boost's pseudo-peripheral search (boost/graph/sloan_ordering.hpp,
// sloan_start_end_vertices): it sizes `std::vector<bool> shrink_trace(maximum_degree)` but indexes
// it by degree, up to maximum_degree itself, whenever a vertex of maximum degree lies in the last
// level of a rooted level structure (out of bounds: undefined behaviour). We pass it a degree map
// over the graph plus ONE extra isolated vertex whose "degree" is maximum_degree + 1. Then
// shrink_trace has maximum_degree + 1 entries and every real degree is in bounds; the extra vertex
// is never in a last level (it is unreachable, distance 0, and the levels have depth >= 1 for our
// connected graphs), never the minimum-degree start, and never ordered (sloan_ordering only
// orders the component of s). Its only effect: an unreachable vertex is counted in level 0 of
// every rooted level structure, so every width w becomes max(w, 2); for a chain (all widths 1)
// that changes no comparison, for the ladder the widths that decide are > 2. sloan_ordering
// itself gets the true degrees. The (s, e) so found are Boost's own choice.
#include "fixture.hpp"

#include <benchmark/benchmark.h>

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/sloan_ordering.hpp>

#include <map>
#include <numeric>
#include <string>
#include <vector>

namespace {

using namespace skymbd;
using namespace skymbd::bench;

using BoostGraph = boost::adjacency_list<boost::vecS, boost::vecS, boost::undirectedS>;
using Vertex = boost::graph_traits<BoostGraph>::vertex_descriptor;

struct OrderingCase {
  linalg::Graph g;
  std::vector<int> blocks;
  BoostGraph bg;  // g plus one isolated vertex (index g.size()), see the header comment
};

OrderingCase& orderingCase(const std::string& model) {
  static std::map<std::string, std::unique_ptr<OrderingCase>> cache;
  auto& slot = cache[model];
  if (slot) return *slot;
  slot = std::make_unique<OrderingCase>();
  const System sys(modelByName(model));
  slot->g = jointGraph(sys);
  slot->blocks = jointBlocks(sys);
  const int n = slot->g.size();
  slot->bg = BoostGraph(static_cast<std::size_t>(n) + 1);
  for (int u = 0; u < n; ++u)
    for (int k = slot->g.start[u]; k < slot->g.start[u + 1]; ++k)
      if (u < slot->g.adj[k]) boost::add_edge(u, slot->g.adj[k], slot->bg);
  return *slot;
}

/// Boost's Sloan ordering of the component of its start vertex; returns (order, s, e).
struct BoostResult {
  linalg::Ordering order;
  Vertex s = 0, e = 0;
};

BoostResult boostSloan(BoostGraph& bg, int n) {
  const auto index = boost::get(boost::vertex_index, bg);
  std::vector<int> degree(static_cast<std::size_t>(n) + 1, 0), start_degree;
  int maxdeg = 0;
  for (int v = 0; v < n; ++v) {
    degree[v] = static_cast<int>(boost::out_degree(v, bg));
    maxdeg = std::max(maxdeg, degree[v]);
  }
  start_degree = degree;
  start_degree[n] = maxdeg + 1;  // the isolated guard vertex
  std::vector<boost::default_color_type> color(static_cast<std::size_t>(n) + 1);
  std::vector<int> priority(static_cast<std::size_t>(n) + 1, 0);
  auto color_map = boost::make_iterator_property_map(color.begin(), index);
  BoostResult r;
  r.e = boost::sloan_start_end_vertices(bg, r.s, color_map, boost::make_iterator_property_map(start_degree.begin(), index));
  r.order.resize(static_cast<std::size_t>(n));
  const auto last = boost::sloan_ordering(bg, r.s, r.e, r.order.begin(), color_map,
                                          boost::make_iterator_property_map(degree.begin(), index),
                                          boost::make_iterator_property_map(priority.begin(), index), 1, 2);
  if (last != r.order.end()) fail("boost::sloan_ordering did not order every vertex (graph not connected?)");
  return r;
}

void checkPermutation(const linalg::Ordering& o, int n, const std::string& who) {
  std::vector<char> seen(static_cast<std::size_t>(n), 0);
  if (static_cast<int>(o.size()) != n) fail(who + ": ordering has the wrong length");
  for (int v : o) {
    if (v < 0 || v >= n || seen[v]) fail(who + ": ordering is not a permutation");
    seen[v] = 1;
  }
}

void setProfiles(benchmark::State& state, const OrderingCase& oc, const linalg::Ordering& o) {
  const std::vector<int> ones(oc.blocks.size(), 1);
  state.counters["nodes"] = oc.g.size();
  state.counters["profile"] =
      static_cast<double>(linalg::envelopeProfile(linalg::envelopeFirstColumns(oc.g, o, oc.blocks)));
  state.counters["node_profile"] = static_cast<double>(linalg::envelopeProfile(linalg::envelopeFirstColumns(oc.g, o, ones)));
  state.counters["first_node"] = o.front();
  state.counters["last_node"] = o.back();
}

void oursBench(benchmark::State& state, const std::string& model) {
  OrderingCase& oc = orderingCase(model);
  linalg::Ordering o;
  for (auto _ : state) {
    o = linalg::sloanOrdering(oc.g);
    benchmark::DoNotOptimize(o.data());
    benchmark::ClobberMemory();
  }
  checkPermutation(o, oc.g.size(), "ours/" + model);
  setProfiles(state, oc, o);
}

void boostBench(benchmark::State& state, const std::string& model) {
  OrderingCase& oc = orderingCase(model);
  BoostResult r;
  for (auto _ : state) {
    r = boostSloan(oc.bg, oc.g.size());
    benchmark::DoNotOptimize(r.order.data());
    benchmark::ClobberMemory();
  }
  checkPermutation(r.order, oc.g.size(), "boost/" + model);
  setProfiles(state, oc, r.order);
  state.counters["start"] = static_cast<double>(r.s);
  state.counters["end"] = static_cast<double>(r.e);
}

const bool registered = [] {
  for (const std::string m : {"chain10000", "ladder"}) {
    benchmark::RegisterBenchmark(("BM_Sloan/ours/" + m).c_str(), oursBench, m)->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("BM_Sloan/boost/" + m).c_str(), boostBench, m)->Unit(benchmark::kMicrosecond);
  }
  return true;
}();

}  // namespace
