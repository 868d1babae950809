// The joints of the hand model that the hand motions drive (private to synth/).
#pragma once

#include <kcgmm/core/model.hpp>

#include <array>
#include <string>

namespace kcgmm::synth {

struct FingerJoints {
  int mcp = -1, pip = -1, dip = -1;  // Hardy-Spicer, revolute, revolute
};

struct HandJoints {
  int thumb_cmc = -1, thumb_mcp = -1, thumb_ip = -1;  // spherical, revolute, revolute
  std::array<FingerJoints, 4> fingers;                // index, middle, ring, little
};

inline constexpr std::array<const char*, 4> kFingerNames = {"index", "middle", "ring", "little"};

// The joints by their names in models/hand.yaml (thumb_cmc, thumb_mcp, thumb_ip,
// index_mcp ... little_dip). Throws OptionError("<what> needs ...") naming the
// first joint that is missing or of another type.
HandJoints find_hand_joints(const Model& model, const std::string& what);

}  // namespace kcgmm::synth
