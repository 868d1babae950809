// A user's joint convention from an init of joints (joint_convention.hpp).
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/joint_convention.hpp>
#include <kcgmm/core/model.hpp>
#include <kcgmm/core/track.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace kcgmm {

namespace {

// The shape's longest extent (m): a cylinder's length or its diameter, an
// ellipsoid's or a box's largest full axis.
double segment_length(const Segment& segment) { return 2 * segment.shape.half_extents.maxCoeff(); }

// The segments a named point moves with and its position, as named_points() has it.
bool owners(const Model& model, const std::string& name, std::vector<int>& segments) {
  for (const Joint& j : model.joints)
    if (j.name == name) {
      segments = {j.head, j.tail};
      return true;
    }
  for (const Site& s : model.sites)
    if (s.name == name) {
      segments = {s.segment};
      return true;
    }
  return false;
}

// Whether the model's rest pose is its own mirror image across the plane x = 0,
// its sides exchanged (left_X for right_X): then a point's offset in left_X's
// frame is, mirrored (x negated), the same point's offset in right_X's frame,
// for every rest rotation is the identity. Judged on the joints' anchors and
// axes by direction, not length, so that segments calibrated to a body whose
// two sides differ a little still count: each sided joint's anchors and axis
// mirrored point within 25° of its other side's (an axis either way), and an
// unsided joint's anchors lie near the plane (|x| under a quarter of their
// length). A model without sided joints (a hand) is not mirrored.
bool mirrored_in_x(const Model& model) {
  const double cos_limit = std::cos(25.0 * 3.14159265358979 / 180.0);
  auto mirror = [](Vec3 v) {
    v.x() = -v.x();
    return v;
  };
  auto agree = [&](const Vec3& a, const Vec3& b, bool either_way) {
    const double na = a.norm(), nb = b.norm();
    if (na < 1e-6 && nb < 1e-6) return true;
    if (na < 1e-6 || nb < 1e-6) return false;
    const double c = a.dot(b) / (na * nb);
    return c >= cos_limit || (either_way && -c >= cos_limit);
  };
  auto on_plane = [](const Vec3& a) { return std::abs(a.x()) <= 0.25 * a.norm() + 1e-6; };
  bool sided = false;
  for (const Joint& j : model.joints) {
    const std::string other = swap_side(j.name);  // model.hpp: the name itself when it has no side
    if (other == j.name) {
      if (!on_plane(j.a_head) || !on_plane(j.a_tail)) return false;
      continue;
    }
    sided = true;
    const int k = model.joint_index(other);
    if (k < 0) return false;
    const Joint& m = model.joints[k];
    if (swap_side(model.segments[j.tail].name) != model.segments[m.tail].name) return false;
    if (!agree(mirror(j.a_head), m.a_head, false) || !agree(mirror(j.a_tail), m.a_tail, false)) return false;
    if (j.type != JointType::spherical &&
        (!agree(mirror(j.q_head), m.q_head, true) || !agree(mirror(j.q_tail), m.q_tail, true)))
      return false;
  }
  return sided;
}

// Each left_X offset and its right_X one replaced by their mean, one of them
// mirrored (JointConventionOptions::pool_sides). A pair with a refused side is
// left as it is. Returns the pairs pooled.
std::size_t pool_sides(JointConvention& convention) {
  std::size_t pairs = 0;
  for (JointOffset& a : convention.offsets) {
    if (a.name.rfind("left_", 0) != 0 || a.refused) continue;
    for (JointOffset& b : convention.offsets) {
      if (b.name != swap_side(a.name) || b.refused || b.local.size() != a.local.size()) continue;
      for (std::size_t s = 0; s < a.local.size(); ++s) {
        Vec3 mean = 0.5 * (a.local[s] + Vec3(-b.local[s].x(), b.local[s].y(), b.local[s].z()));
        a.local[s] = mean;
        mean.x() = -mean.x();
        b.local[s] = mean;
      }
      a.length = a.local[0].norm();  // in the first segment's frame, as describe() prints it
      b.length = b.local[0].norm();
      ++pairs;
    }
  }
  return pairs;
}

// The init's left and right against the reference fit's: an init joint named
// left_X (right_X) that lies nearer the fit's right_X (left_X) than its own
// says that the init and the fit are mirror images or turned about each other
// (an init with its limbs or its body's front swapped, fitted as given or
// turned back). Offsets measured then are a side's width and turn with the
// wrong segments; a user's convention moves a point, it does not change sides.
// The first such joint, with both distances, or "" when none.
std::string sides_disagree(const std::map<std::string, Vec3>& model_points, const std::map<std::string, Vec3>& joints) {
  const std::pair<std::string, std::string> sides[] = {{"left_", "right_"}, {"right_", "left_"}};
  for (const auto& [name, u] : joints)
    for (const auto& [side, other] : sides) {
      if (name.rfind(side, 0) != 0 || !u.allFinite()) continue;
      const std::string mirror = other + name.substr(side.size());
      const auto own = model_points.find(name), opposite = model_points.find(mirror);
      if (own == model_points.end() || opposite == model_points.end()) continue;
      const double d_own = (u - own->second).norm(), d_opposite = (u - opposite->second).norm();
      if (d_opposite < d_own) {
        char buffer[320];
        std::snprintf(buffer, sizeof buffer,
                      "the init's %s is %.1f cm from the fit's %s and %.1f cm from its own: the init's left and right "
                      "are not the fit's (a mirrored or turned init), so the model's convention is kept",
                      name.c_str(), 100 * d_opposite, mirror.c_str(), 100 * d_own);
        return buffer;
      }
    }
  return "";
}

// The median of each component (the mean of the two middle values for an even count).
Vec3 component_median(const std::vector<Vec3>& v) {
  Vec3 out;
  for (int c = 0; c < 3; ++c) {
    std::vector<double> x;
    for (const Vec3& p : v) x.push_back(p[c]);
    std::sort(x.begin(), x.end());
    const std::size_t n = x.size();
    out[c] = n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
  }
  return out;
}

}  // namespace

std::string JointConventionOptions::validate() const {
  if (!(max_fraction > 0) || !std::isfinite(max_fraction)) return "joint convention: max_fraction must be positive";
  return "";
}

bool JointConvention::empty() const {
  return std::none_of(offsets.begin(), offsets.end(), [](const JointOffset& o) { return !o.refused; });
}

JointConvention estimate_joint_convention(const Model& model, const Pose& reference,
                                          const std::map<std::string, Vec3>& joints,
                                          const JointConventionOptions& options) {
  if (const std::string why = options.validate(); !why.empty()) throw OptionError(why);
  if (reference.components.size() != model.segments.size())
    throw Error("estimate_joint_convention: the reference pose does not match model '" + model.name + "'");
  const std::map<std::string, Vec3> model_points = named_points(model, reference);
  JointConvention convention;
  if (const std::string why = sides_disagree(model_points, joints); !why.empty()) {
    convention.not_estimated = why;
    return convention;
  }
  for (const auto& [name, u] : joints) {
    JointOffset o;
    o.name = name;
    const auto p = model_points.find(name);
    if (p == model_points.end() || !owners(model, name, o.segments) || !u.allFinite()) {
      convention.unmatched.push_back(name);
      continue;
    }
    const Vec3 delta = u - p->second;
    o.length = delta.norm();
    double shortest = segment_length(model.segments[o.segments[0]]);
    for (int s : o.segments) {
      o.local.push_back(reference.components[s].R.transpose() * delta);
      shortest = std::min(shortest, segment_length(model.segments[s]));
    }
    o.bound = options.max_fraction * shortest;
    o.refused = !(o.length <= o.bound);
    convention.offsets.push_back(std::move(o));
  }
  if (options.pool_sides && mirrored_in_x(model)) convention.pooled_pairs = pool_sides(convention);
  return convention;
}

void apply_joint_convention(const Model& model, const Pose& pose, const JointConvention& convention,
                            std::map<std::string, Vec3>& points) {
  for (const JointOffset& o : convention.offsets) {
    if (o.refused) continue;
    const auto p = points.find(o.name);
    if (p == points.end()) continue;
    Vec3 shift = Vec3::Zero();
    for (std::size_t k = 0; k < o.segments.size(); ++k)
      if (o.segments[k] >= 0 && o.segments[k] < model.num_segments())
        shift += pose.components[o.segments[k]].R * o.local[k];
    p->second += shift / double(o.segments.size());
  }
}

JointConvention joint_convention_from_init(const Model& model, const FrameSource& frames, const Pose& start,
                                           const TrackOptions& options, const std::map<std::string, Vec3>& joints,
                                           const JointConventionOptions& convention,
                                           const std::map<std::size_t, std::map<std::string, Vec3>>& later) {
  TrackOptions first = options;
  first.max_frames = 1;
  first.joint_convention = {};
  if (options.recovery.enabled && options.recovery.check_first) {
    // The tracker will search the first frame: when a look-alike (the body
    // turned, the limbs swapped) replaces the init's fit there, the init's
    // joints are not where the body is, and offsets measured against either
    // pose would be as long as a hip's width, turning with the segments.
    // Decided first, so that such an init is not also fitted for nothing.
    // (The search's look-ahead frames lie in the range, as in the run.)
    TrackOptions searched = first;
    searched.max_frames = 1 + static_cast<std::size_t>(std::max(0, options.recovery.lookahead));
    // Whether the init is rejected is the look-alikes' verdict; the hull search
    // runs only after it and would not change it (RecoveryOptions::hull_search).
    searched.recovery.hull_search = false;
    std::string from;
    track(model, frames, start, searched, [&](const FrameResult& r) {
      if (r.index == options.first_frame && r.recovered) from = r.recovery;
    });
    if (!from.empty()) {
      JointConvention none;
      none.not_estimated = "the first frame's recovery search replaced the init's fit ('" + from +
                           "'): the init's joints are not the body's, so the model's convention is kept";
      return none;
    }
  }
  first.recovery.enabled = false;  // the reference is EM's fit from the init, nothing searched
  if (!later.empty()) first.max_frames = 1 + later.rbegin()->first;
  Pose reference = start;
  std::vector<JointConvention> measured;
  std::size_t left_out = 0;
  track(model, frames, start, first, [&](const FrameResult& r) {
    const std::size_t k = r.index - options.first_frame;
    if (k == 0) reference = r.pose;
    const auto at = later.find(k);
    if (k == 0 || at == later.end()) return;
    JointConvention c = estimate_joint_convention(model, r.pose, at->second, convention);
    if (!c.not_estimated.empty()) ++left_out;
    else measured.push_back(std::move(c));
  });
  JointConvention out = estimate_joint_convention(model, reference, joints, convention);
  out.frames_left_out = left_out;
  if (!out.not_estimated.empty() || measured.empty()) return out;
  // Each offset's components: the median over the frames that measured it.
  for (JointOffset& o : out.offsets) {
    std::vector<std::vector<Vec3>> local(o.local.size());
    for (std::size_t s = 0; s < o.local.size(); ++s) local[s].push_back(o.local[s]);
    for (const JointConvention& c : measured)
      for (const JointOffset& m : c.offsets)
        if (m.name == o.name && m.local.size() == o.local.size())
          for (std::size_t s = 0; s < m.local.size(); ++s) local[s].push_back(m.local[s]);
    for (std::size_t s = 0; s < o.local.size(); ++s) o.local[s] = component_median(local[s]);
    o.length = o.local[0].norm();
    o.refused = !(o.length <= o.bound);
  }
  out.frames = 1 + measured.size();
  return out;
}

std::string describe(const Model& model, const JointConvention& convention) {
  if (!convention.not_estimated.empty()) return "joint convention from the init: none, " + convention.not_estimated;
  std::string applied, refused;
  char buffer[160];
  for (const JointOffset& o : convention.offsets) {
    std::string where = model.segments[o.segments[0]].name;
    if (o.segments.size() > 1) where += "/" + model.segments[o.segments[1]].name;
    if (o.refused) {
      std::snprintf(buffer, sizeof buffer, " %s %.1f cm (> %.1f cm, %s)", o.name.c_str(), 100 * o.length, 100 * o.bound,
                    where.c_str());
      refused += buffer;
    } else {
      const Vec3& d = o.local[0];  // in the first segment's frame
      std::snprintf(buffer, sizeof buffer, " %s %.1f cm (%s: %+.1f %+.1f %+.1f)", o.name.c_str(), 100 * o.length,
                    where.c_str(), 100 * d.x(), 100 * d.y(), 100 * d.z());
      applied += buffer;
    }
  }
  std::string measured;
  if (convention.frames > 1 || convention.frames_left_out > 0) {
    std::snprintf(buffer, sizeof buffer, " measured on %zu frames (each component the median)", convention.frames);
    measured = buffer;
    if (convention.frames_left_out > 0) {
      std::snprintf(buffer, sizeof buffer, ", %zu left out: their fit has the init's left and right the other way",
                    convention.frames_left_out);
      measured += buffer;
    }
  }
  if (convention.pooled_pairs > 0) {
    std::snprintf(buffer, sizeof buffer, ", left and right pooled as mirror images (%zu pairs)",
                  convention.pooled_pairs);
    measured += buffer;
  }
  std::string line = "joint convention from the init" + measured +
                     " (offset, in the segment's frame, cm):" + (applied.empty() ? std::string(" none") : applied);
  if (!refused.empty()) line += "; refused as longer than the bound, kept in the model's convention:" + refused;
  if (!convention.unmatched.empty()) {
    line += "; not model points, ignored:";
    for (const std::string& n : convention.unmatched) line += " " + n;
  }
  return line;
}

}  // namespace kcgmm
