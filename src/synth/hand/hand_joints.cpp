#include "hand_joints.hpp"

#include <kcgmm/core/error.hpp>

namespace kcgmm::synth {

HandJoints find_hand_joints(const Model& model, const std::string& what) {
  auto find = [&](const std::string& name, JointType type) {
    const int j = model.joint_index(name);
    if (j < 0)
      throw OptionError(what + " needs the hand model's joints (models/hand.yaml): model '" + model.name +
                        "' has no joint '" + name + "'");
    if (model.joints[j].type != type)
      throw OptionError(what + ": joint '" + name + "' of model '" + model.name + "' must be " + to_string(type) +
                        ", is " + to_string(model.joints[j].type));
    return j;
  };
  HandJoints h;
  h.thumb_cmc = find("thumb_cmc", JointType::spherical);
  h.thumb_mcp = find("thumb_mcp", JointType::revolute);
  h.thumb_ip = find("thumb_ip", JointType::revolute);
  for (int f = 0; f < 4; ++f) {
    const std::string n = kFingerNames[f];
    h.fingers[f] = {find(n + "_mcp", JointType::hardy_spicer), find(n + "_pip", JointType::revolute),
                    find(n + "_dip", JointType::revolute)};
  }
  return h;
}

}  // namespace kcgmm::synth
