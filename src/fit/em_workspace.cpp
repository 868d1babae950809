#include "fit/em_workspace.hpp"

#include <kcgmm/core/error.hpp>

namespace kcgmm {

EmWorkspace::EmWorkspace(const Model& model) : segments_(model.num_segments()) {
  model.tree();  // a stale tree is refused here, once, not in the loop
  for (const Joint& J : model.joints) joints_.push_back({J.head, J.tail});
}

void EmWorkspace::check(const Model& model) const {
  bool same = segments_ == model.num_segments() && joints_.size() == model.joints.size();
  for (std::size_t j = 0; same && j < joints_.size(); ++j)
    same = joints_[j][0] == model.joints[j].head && joints_[j][1] == model.joints[j].tail;
  if (!same) throw OptionError("EM workspace: built for another model than '" + model.name + "'");
}

}  // namespace kcgmm
