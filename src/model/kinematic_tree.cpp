// The model's kinematic tree (model.hpp: KinematicTree), derived from the
// joints once and checked against them on every read.
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/model.hpp>

namespace kcgmm {

void Model::compute_tree() {
  const int K = num_segments();
  KinematicTree t;
  t.parent_joint.assign(K, -1);
  t.parent.assign(K, -1);
  t.child_joints.assign(K, {});
  t.forest = true;
  tree_joints_.clear();
  for (int j = 0; j < num_joints(); ++j) {
    const int head = joints[j].head, tail = joints[j].tail;
    tree_joints_.push_back({head, tail});
    const bool exists = head >= 0 && head < K && tail >= 0 && tail < K;
    if (!exists || head == tail || t.parent_joint[tail] >= 0) {  // the first joint into a segment is its parent
      t.forest = false;
      continue;
    }
    t.parent_joint[tail] = j;
    t.parent[tail] = head;
    t.child_joints[head].push_back(j);
  }
  for (int i = 0; i < K; ++i)
    if (t.parent_joint[i] < 0) t.segment_order.push_back(i);
  for (std::size_t k = 0; k < t.segment_order.size(); ++k)
    for (int j : t.child_joints[t.segment_order[k]]) t.segment_order.push_back(joints[j].tail);
  for (int i : t.segment_order)
    if (t.parent_joint[i] >= 0) t.joint_order.push_back(t.parent_joint[i]);
  if (static_cast<int>(t.segment_order.size()) != K) t.forest = false;  // a cycle
  tree_ = std::move(t);
  tree_segments_ = K;
}

const KinematicTree& Model::tree() const {
  bool current = tree_segments_ == num_segments() && tree_joints_.size() == joints.size();
  for (std::size_t j = 0; current && j < joints.size(); ++j)
    current = tree_joints_[j][0] == joints[j].head && tree_joints_[j][1] == joints[j].tail;
  if (!current)
    throw OptionError("model '" + name +
                      "': its stored kinematic tree is not that of its segments and joints (call compute_tree() or "
                      "compute_rest_centers() after changing them)");
  return tree_;
}

}  // namespace kcgmm
