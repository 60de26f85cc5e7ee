#pragma once
// Joint centres with the skeletons' conventions removed, for the photo bench: the true skeleton (MakeHuman)
// places some joints by its own rules (its spine03 at the back, its head joint behind H-Anim's skullbase), an
// offset common to every body. Each joint's offset (fitted - true) averaged over the OTHER bodies
// (leave-one-out, so it is not fitted to the body scored) is subtracted; what is left is what the fit gets
// wrong for this visitor. Like tools/bench_chain.py's "joints -bias".

#include <map>
#include <string>
#include <vector>

#include "core/mesh.h"

namespace station::photo::testing {

// One case's joint errors once the other cases' mean offset per joint is removed: metres per joint (joints
// none of `others` has are left out) and their mean (0 when none is left).
struct BiasRemoved {
  std::map<std::string, double> perJoint;
  double mean = 0.0;
};

inline BiasRemoved biasRemoved(const std::map<std::string, Vec3>& mine,
                               const std::vector<const std::map<std::string, Vec3>*>& others) {
  BiasRemoved out;
  for (const auto& [name, offset] : mine) {
    Vec3 bias = Vec3::Zero();
    int n = 0;
    for (const std::map<std::string, Vec3>* o : others) {
      auto it = o->find(name);
      if (it == o->end()) continue;
      bias += it->second;
      ++n;
    }
    if (n == 0) continue;
    out.perJoint[name] = (offset - bias / n).norm();
    out.mean += out.perJoint[name];
  }
  if (!out.perJoint.empty()) out.mean /= static_cast<double>(out.perJoint.size());
  return out;
}

}  // namespace station::photo::testing
