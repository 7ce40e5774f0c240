#include "partition/partition.hpp"

#include <metis.h>

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace skymbd {

Partition partitionFromModel(const Model& model) {
  if (model.subsystems.empty()) throw std::invalid_argument("the model has no subsystems section");
  Partition p;
  p.body_subsystem.assign(static_cast<std::size_t>(model.numBodies()), -1);
  for (std::size_t k = 0; k < model.subsystems.size(); ++k) {
    p.names.push_back(model.subsystems[k].name);
    for (int b : model.subsystems[k].bodies) p.body_subsystem[b] = static_cast<int>(k);
  }
  return p;
}

Partition partitionAutomatic(const Model& model, int k) {
  const int nb = model.numBodies();  // planar or spatial
  if (k < 1 || k > nb)
    throw std::invalid_argument("cannot partition " + std::to_string(nb) + " bodies into " + std::to_string(k) +
                                " subsystems");
  Partition p;
  for (int s = 0; s < k; ++s) {
    std::string name = "S";  // (not "S" + to_string: GCC 12 warns falsely of -Wrestrict there)
    name += std::to_string(s + 1);
    p.names.push_back(name);
  }
  p.body_subsystem.assign(static_cast<std::size_t>(nb), 0);
  if (k == 1) return p;
  // body graph in CSR: an edge per joint between two bodies
  std::vector<std::vector<idx_t>> adj(static_cast<std::size_t>(nb));
  for (int c = 0; c < model.numConstraintElements(); ++c) {
    int b[3];
    const int n = model.constraintBodies(c, b);
    for (int x = 0; x < n; ++x)
      for (int y = 0; y < n; ++y)
        if (x != y && b[x] != kGround && b[y] != kGround) adj[b[x]].push_back(b[y]);
  }
  std::vector<idx_t> xadj(1, 0), adjncy;
  for (auto& a : adj) {
    std::sort(a.begin(), a.end());
    a.erase(std::unique(a.begin(), a.end()), a.end());
    adjncy.insert(adjncy.end(), a.begin(), a.end());
    xadj.push_back(static_cast<idx_t>(adjncy.size()));
  }
  // connected? METIS can only ask for contiguous parts then
  std::vector<char> seen(static_cast<std::size_t>(nb), 0);
  std::vector<int> stack = {0};
  seen[0] = 1;
  int reached = 1;
  while (!stack.empty()) {
    const int v = stack.back();
    stack.pop_back();
    for (idx_t e = xadj[v]; e < xadj[v + 1]; ++e)
      if (!seen[adjncy[e]]) seen[adjncy[e]] = 1, ++reached, stack.push_back(static_cast<int>(adjncy[e]));
  }
  idx_t nvtxs = nb, ncon = 1, nparts = k, objval = 0;
  idx_t options[METIS_NOPTIONS];
  METIS_SetDefaultOptions(options);
  options[METIS_OPTION_SEED] = 20261212;
  options[METIS_OPTION_CONTIG] = reached == nb ? 1 : 0;
  options[METIS_OPTION_NUMBERING] = 0;
  std::vector<idx_t> part(static_cast<std::size_t>(nb), 0);
  if (adjncy.empty()) {
    // no body-body joints: deal the bodies out in order
    for (int b = 0; b < nb; ++b) part[b] = static_cast<idx_t>(static_cast<long>(b) * k / nb);
  } else {
    // k-way first; on small graphs it can leave parts empty, then recursive bisection, then
    // contiguous pieces of a breadth-first order
    auto filled = [&] {
      std::vector<char> used(static_cast<std::size_t>(k), 0);
      for (idx_t v : part) used[v] = 1;
      return std::count(used.begin(), used.end(), 1) == k;
    };
    int rc = METIS_PartGraphKway(&nvtxs, &ncon, xadj.data(), adjncy.data(), nullptr, nullptr, nullptr, &nparts, nullptr,
                                 nullptr, options, &objval, part.data());
    if (rc != METIS_OK || !filled()) {
      options[METIS_OPTION_CONTIG] = 0;  // not an option of recursive bisection
      rc = METIS_PartGraphRecursive(&nvtxs, &ncon, xadj.data(), adjncy.data(), nullptr, nullptr, nullptr, &nparts,
                                    nullptr, nullptr, options, &objval, part.data());
    }
    if (rc != METIS_OK || !filled()) {
      std::vector<int> order;
      std::vector<char> in(static_cast<std::size_t>(nb), 0);
      for (int root = 0; root < nb; ++root) {
        if (in[root]) continue;
        in[root] = 1;
        std::size_t h = order.size();
        order.push_back(root);
        for (; h < order.size(); ++h) {
          const int v = order[h];
          for (idx_t e = xadj[v]; e < xadj[v + 1]; ++e)
            if (!in[adjncy[e]]) {
              in[adjncy[e]] = 1;
              order.push_back(static_cast<int>(adjncy[e]));
            }
        }
      }
      for (int i = 0; i < nb; ++i) part[order[i]] = static_cast<idx_t>(static_cast<long>(i) * k / nb);
    }
  }
  // number the subsystems in order of their first body, so that the result reads naturally
  std::vector<int> relabel(static_cast<std::size_t>(k), -1);
  int next = 0;
  for (int b = 0; b < nb; ++b) {
    if (relabel[part[b]] < 0) relabel[part[b]] = next++;
    p.body_subsystem[b] = relabel[part[b]];
  }
  return p;
}

JointClasses classifyJoints(const Model& model, const Partition& p) {
  JointClasses jc;
  jc.inboard.assign(static_cast<std::size_t>(p.count()), {});
  // over the constraint elements (joints, then drivers): inboard when every body that is not
  // the ground lies in one subsystem
  for (int c = 0; c < model.numConstraintElements(); ++c) {
    int b[3];
    const int n = model.constraintBodies(c, b);
    int s = -1;
    bool inboard = true;
    for (int k = 0; k < n; ++k) {
      if (b[k] == kGround) continue;
      const int sk = p.body_subsystem[b[k]];
      if (s >= 0 && sk != s) inboard = false;
      s = s < 0 ? sk : s;
    }
    if (inboard) jc.inboard[std::max(s, 0)].push_back(c);
    else jc.interface.push_back(c);
  }
  return jc;
}

std::string describePartition(const Model& model, const Partition& p) {
  const JointClasses jc = classifyJoints(model, p);
  std::ostringstream os;
  for (int s = 0; s < p.count(); ++s) {
    int nb = 0;
    for (int b : p.body_subsystem) nb += b == s;
    const std::size_t nj = jc.inboard[s].size();
    os << "subsystem " << p.names[s] << ": " << nb << (nb == 1 ? " body, " : " bodies, ") << nj
       << (nj == 1 ? " inboard joint\n" : " inboard joints\n");
  }
  os << "interface joints (" << jc.interface.size() << "):";
  const std::size_t shown = std::min<std::size_t>(jc.interface.size(), 20);
  for (std::size_t k = 0; k < shown; ++k) os << ' ' << model.constraintName(jc.interface[k]);
  if (shown < jc.interface.size()) os << " ...";
  os << '\n';
  return os.str();
}

}  // namespace skymbd
