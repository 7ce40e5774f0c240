// A mechanism with many closed loops: two rails of pinned links, each pinned to the ground at
// its first node, joined by rung links every few nodes. Node positions are slightly irregular
// (no parallelograms, so no redundant constraints); every link's length is the distance of its
// two nodes, so the initial state is consistent.
#pragma once

#include "model/model.hpp"

namespace skymbd::io {

/// links: links per rail; rung_every: a rung at every rung_every-th node (from the first free one).
Model makeLadder(int links, int rung_every = 3);

}  // namespace skymbd::io
