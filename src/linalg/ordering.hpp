// Orderings of the nodes of a sparse symmetric pattern, for profile (envelope) reduction.
// A node stands for a block of rows (a joint's constraint equations); the envelope of the
// scalar matrix follows from the node order, the graph and the block sizes.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace skymbd::linalg {

/// Undirected graph in compressed adjacency form (no self loops, each edge both ways).
struct Graph {
  std::vector<int> start;  ///< (n+1) offsets into adj
  std::vector<int> adj;    ///< (2 * edges) neighbours
  int size() const { return static_cast<int>(start.size()) - 1; }
  int degree(int v) const { return start[v + 1] - start[v]; }
  /// Builds from an edge list; duplicates and self loops are dropped.
  static Graph fromEdges(int n, const std::vector<std::pair<int, int>>& edges);
};

/// order[k] = node placed at position k.
using Ordering = std::vector<int>;

Ordering naturalOrdering(const Graph& g);
/// A seeded random permutation: the "poor ordering" of the paper's Fig. 2.
Ordering shuffledOrdering(const Graph& g, std::uint64_t seed);
/// Sloan's profile and wavefront reduction (Sloan 1986), weights W1 = 1, W2 = 2, applied to
/// one connected component at a time, components in order of their lowest node.
Ordering sloanOrdering(const Graph& g);
/// Sloan with a given end: in each component that holds nodes of end_nodes, the distances of the
/// priority function are taken from that set and the start is a farthest node from it, so the
/// order finishes at the set. The partitioned solver ends each subsystem at its interface
/// joints this way: a chain cut at both ends is numbered from the middle outwards, keeping the
/// envelope banded, where hanging the far end behind the rest would give it a row across the
/// whole subsystem (and a pivot computed by cancelling sums over all of it). The components
/// holding end nodes come first, in the order of their first end node in end_nodes; the rest
/// follow in order of their lowest node. Throws std::invalid_argument for a node out of range.
Ordering sloanOrdering(const Graph& g, const std::vector<int>& end_nodes);
/// Reverse Cuthill–McKee, for comparison.
Ordering rcmOrdering(const Graph& g);

/// `order` with the nodes marked in `last` moved behind all the others (each group keeping its
/// relative order), or the same done to the reversed order, whichever gives the smaller profile
/// for these block sizes (a tie keeps the order as given). The partitioned solver puts the
/// joints on interface bodies last this way, so that interface updates touch trailing rows only.
Ordering withNodesLast(const Graph& g, const Ordering& order, const std::vector<char>& last,
                       const std::vector<int>& block_size);

/// Ordering by name: "natural", "sloan", "rcm", "shuffled".
/// Throws std::invalid_argument for an unknown name.
Ordering orderingByName(std::string_view name, const Graph& g);

/// First column of every scalar row of the envelope for the given node order and block sizes
/// (block_size[v] rows for node v, placed consecutively in order).
std::vector<int> envelopeFirstColumns(const Graph& g, const Ordering& order, const std::vector<int>& block_size);
/// Profile (stored entries, diagonal included) for that envelope.
std::size_t envelopeProfile(const std::vector<int>& first_col);

}  // namespace skymbd::linalg
