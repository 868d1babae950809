// Automatic initialisation of a body from the voxels alone (auto_init.hpp).
#include "track/body_hypotheses.hpp"
#include "track/tracked_objective.hpp"

#include <kcgmm/core/auto_init.hpp>
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/initialize.hpp>
#include <kcgmm/core/kinematics.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

namespace kcgmm {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kExplainedD2 = 9.0;     // Mahalanobis distance 3, squared
constexpr double kMaxWidthFactor = 3.0;  // the widest cylinders the size search tries

const char* const kBodySegments[] = {"torso",       "head",      "left_upper_arm",  "left_lower_arm",
                                     "left_thigh",  "left_shin", "right_upper_arm", "right_lower_arm",
                                     "right_thigh", "right_shin"};

struct Hull {
  Vec3 min = Vec3::Constant(1e30), max = Vec3::Constant(-1e30);
  double voxel = 0;
  double height() const { return max.z() - min.z() + voxel; }
};

Hull measure(const PointSet& p) {
  Hull h;
  h.voxel = p.voxel_size;
  for (std::size_t n = 0; n < p.size(); ++n) {
    const Vec3 v(p.x[n], p.y[n], p.z[n]);
    h.min = h.min.cwiseMin(v);
    h.max = h.max.cwiseMax(v);
  }
  return h;
}

// Every k-th point, so that at most `max_points` remain (0: all).
PointSet subsample(const PointSet& p, std::size_t max_points) {
  if (max_points == 0 || p.size() <= max_points) return p;
  PointSet out;
  out.voxel_size = p.voxel_size;
  out.source = p.source;
  const double step = static_cast<double>(p.size()) / max_points;
  out.reserve(max_points);
  for (std::size_t k = 0; k < max_points; ++k) {
    const auto n = static_cast<std::size_t>(k * step);
    out.push_back(p.x[n], p.y[n], p.z[n]);
  }
  return out;
}

// Lowest and highest z of the pose's solids (their bounding boxes).
std::pair<double, double> z_range(const Model& model, const Pose& pose) {
  double lo = 1e30, hi = -1e30;
  for (int i = 0; i < model.num_segments(); ++i) {
    const auto& c = pose.components[i];
    const Vec3& h = model.segments[i].shape.half_extents;
    const double e = std::abs(c.R(2, 0)) * h[0] + std::abs(c.R(2, 1)) * h[1] + std::abs(c.R(2, 2)) * h[2];
    lo = std::min(lo, c.mu.z() - e);
    hi = std::max(hi, c.mu.z() + e);
  }
  return {lo, hi};
}

// The share of points within Mahalanobis distance 3 of some component.
double explained_share(const Model& model, const PointSet& p, const Pose& pose) {
  if (p.empty()) return 0;
  std::vector<Mat3> precision;
  for (int i = 0; i < model.num_segments(); ++i)
    precision.push_back(kcgmm::precision(model.segments[i], pose.components[i]));
  std::size_t explained = 0;
  for (std::size_t n = 0; n < p.size(); ++n) {
    const Vec3 y(p.x[n], p.y[n], p.z[n]);
    for (int i = 0; i < model.num_segments(); ++i) {
      const Vec3 d = y - pose.components[i].mu;
      if (d.dot(precision[i] * d) <= kExplainedD2) {
        ++explained;
        break;
      }
    }
  }
  return static_cast<double>(explained) / p.size();
}

Mat3 rot_x(double a) { return so3::axis_angle(Vec3::UnitX(), a); }
Mat3 rot_y(double a) { return so3::axis_angle(Vec3::UnitY(), a); }
Mat3 rot_z(double a) { return so3::axis_angle(Vec3::UnitZ(), a); }

// Sets joint `name`'s angles to those nearest the relative rotation R (any joint type).
void set_joint(const Model& model, JointAngles& q, const std::string& name, const Mat3& R) {
  const int j = model.joint_index(name);
  if (j >= 0) q.angles[j] = joint_angles(model.joints[j], R);
}

struct Limbs {
  const char* name;
  double left_x, left_y, right_x, right_y;  // spherical-convention swings (rad): x backward, y toward −x
  double left_bend = 0, right_bend = 0;     // elbow or knee flexion
};

// Arm poses: down, A-pose, T-pose, reaching forward. Left is +x: abduction is −y on the left.
const Limbs kArms[] = {{"down", 0, -0.08, 0, 0.08},
                       {"A-pose", 0, -0.75, 0, 0.75},
                       {"T-pose", 0, -1.5, 0, 1.5},
                       {"forward", -1.3, -0.1, -1.3, 0.1, 0.3, 0.3}};
const Limbs kLegs[] = {{"together", 0, 0, 0, 0},
                       {"left forward", -0.4, 0, 0.3, 0, 0.1, 0.35},
                       {"right forward", 0.3, 0, -0.4, 0, 0.35, 0.1},
                       {"apart", 0, -0.2, 0, 0.2}};

struct Candidate {
  AutoInitHypothesis info;
  Pose pose;
};

double facing_deg(const Model& model, const Pose& pose) {
  const Vec3 front = pose.components[model.root].R * Vec3(0, -1, 0);  // the model faces −y
  return std::atan2(front.y(), front.x()) * 180 / kPi;
}

double angle_between_deg(double a, double b) {
  double d = std::fmod(std::abs(a - b), 360.0);
  return d > 180 ? 360 - d : d;
}

class Search {
 public:
  Search(const Model& model, const AutoInitOptions& options) : model_(model), options_(options) {}

  void score(Candidate& c, const PointSet& points, int iterations) const {
    EmOptions em = options_.em;
    em.max_iterations = iterations;
    // Plain EM for the few iterations that score a hypothesis: SQUAREM's jumps
    // over so short a run rank the hypotheses differently (measured, docs/measurements.md).
    em.acceleration = Acceleration::none;
    const EmReport r = fit(model_, points, c.pose, em);
    c.info.objective_per_point = r.objective / points.size();
    c.info.explained = explained_share(model_, points, c.pose);
    c.info.score = c.info.objective_per_point + options_.explained_weight * c.info.explained;
    c.info.facing_deg = facing_deg(model_, c.pose);
  }

  void set_arms(JointAngles& q, const Limbs& arms, int sides) const {
    if (sides & 1) {
      set_joint(model_, q, "left_shoulder", rot_x(arms.left_x) * rot_y(arms.left_y));
      set_joint(model_, q, "left_elbow", rot_x(-arms.left_bend));
    }
    if (sides & 2) {
      set_joint(model_, q, "right_shoulder", rot_x(arms.right_x) * rot_y(arms.right_y));
      set_joint(model_, q, "right_elbow", rot_x(-arms.right_bend));
    }
  }
  void set_legs(JointAngles& q, const Limbs& legs, int sides) const {
    if (sides & 1) {
      set_joint(model_, q, "left_hip", rot_x(legs.left_x) * rot_y(legs.left_y));
      set_joint(model_, q, "left_knee", rot_x(legs.left_bend));
    }
    if (sides & 2) {
      set_joint(model_, q, "right_hip", rot_x(legs.right_x) * rot_y(legs.right_y));
      set_joint(model_, q, "right_knee", rot_x(legs.right_bend));
    }
  }

  // The hypotheses placed on the hull, each with its yaw and limb poses.
  std::vector<Candidate> hypotheses(const PointSet& points, const Hull& hull) const {
    // The torso band: its centroid places the torso, its principal axis gives two more yaws.
    const double z0 = hull.min.z() + 0.45 * hull.height(), z1 = hull.min.z() + 0.70 * hull.height();
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
    std::size_t n = 0;
    for (std::size_t k = 0; k < points.size(); ++k)
      if (points.z[k] >= z0 && points.z[k] <= z1) {
        const Eigen::Vector2d v(points.x[k], points.y[k]);
        mean += v;
        scatter += v * v.transpose();
        ++n;
      }
    if (n == 0) {  // no torso band (cannot happen for a hull this tall, but stay defined)
      mean = 0.5 * Eigen::Vector2d(hull.min.x() + hull.max.x(), hull.min.y() + hull.max.y());
      n = 1;
      scatter = mean * mean.transpose();
    }
    mean /= static_cast<double>(n);
    scatter = scatter / static_cast<double>(n) - mean * mean.transpose();
    std::vector<double> yaws;
    const int steps = std::max(1, static_cast<int>(std::lround(360.0 / options_.yaw_step_deg)));
    for (int k = 0; k < steps; ++k) yaws.push_back(2 * kPi * k / steps);
    {
      // Shoulders across: the body's x axis along the band's major axis.
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(scatter);
      const Eigen::Vector2d major = eig.eigenvectors().col(1);
      const double yaw = std::atan2(major.y(), major.x());
      yaws.push_back(yaw);
      yaws.push_back(yaw + kPi);
    }
    const double floor = hull.min.z() - 0.5 * hull.voxel;
    std::vector<Candidate> out;
    for (const double yaw : yaws)
      for (const Limbs& arms : kArms)
        for (const Limbs& legs : kLegs) {
          JointAngles q = zero_angles(model_);
          q.root_rotation = rot_z(yaw);
          set_arms(q, arms, 3);
          set_legs(q, legs, 3);
          q.root_center = Vec3::Zero();
          Pose pose = forward_kinematics(model_, q);
          const double lowest = z_range(model_, pose).first;
          q.root_center = Vec3(mean.x(), mean.y(), floor - lowest);
          Candidate c;
          c.pose = forward_kinematics(model_, q);
          c.info.yaw_deg = std::remainder(yaw * 180 / kPi, 360.0);
          char name[160];
          std::snprintf(name, sizeof name, "yaw %.0f deg, arms %s, legs %s", c.info.yaw_deg, arms.name, legs.name);
          c.info.name = name;
          out.push_back(std::move(c));
        }
    return out;
  }

  // One limb at a time (1: left, 2: right, 3: both), the best whole-body fit's
  // arms and legs are each tried in every other pose; a change is kept when it
  // raises the score (the body search picks one pose for both arms).
  void refine_limbs(Candidate& best, const PointSet& points) const {
    std::string changes[2][2];  // [side][arm, leg]: the pose a limb was changed to
    for (int side = 1; side <= 2; ++side)
      for (int limb = 0; limb < 2; ++limb) {
        const std::size_t n = limb == 0 ? std::size(kArms) : std::size(kLegs);
        for (std::size_t k = 0; k < n; ++k) {
          JointAngles q = joint_angles(model_, best.pose);
          if (limb == 0) set_arms(q, kArms[k], side);
          else set_legs(q, kLegs[k], side);
          Candidate c = best;
          c.pose = forward_kinematics(model_, q);
          for (int i = 0; i < model_.num_segments(); ++i) c.pose.components[i].pi = best.pose.components[i].pi;
          score(c, points, options_.refine_iterations / 2);
          if (c.info.score > best.info.score) {
            changes[side - 1][limb] = limb == 0 ? kArms[k].name : kLegs[k].name;
            best = std::move(c);
          }
        }
      }
    for (int side = 0; side < 2; ++side)
      for (int limb = 0; limb < 2; ++limb)
        if (!changes[side][limb].empty())
          best.info.name += std::string(", then ") + (side == 0 ? "left " : "right ") + (limb == 0 ? "arm " : "leg ") +
                            changes[side][limb];
  }

  // Tracks the candidate over the frames from its own frame on; the summed objective.
  double track_objective(const Pose& pose, const std::vector<PointSet>& frames) const {
    return detail::tracked_objective(model_, frames, pose, options_.em);
  }

 private:
  const Model& model_;
  const AutoInitOptions& options_;
};

// The model's rest height: lowest to highest point of its solids.
double rest_height(const Model& model) {
  const auto [lo, hi] = z_range(model, forward_kinematics(model, zero_angles(model)));
  return hi - lo;
}

// The whole model scaled by s about its root's rest centre: every segment's
// shape (lengths and widths), joint anchors and sites — a smaller or larger body
// of the same proportions; `width` also widens the cylinders (torso, limbs)
// across their axis.
Model scaled_model(const Model& model, double s, double width = 1) {
  Model out = model;
  for (Segment& seg : out.segments) {
    seg.shape.half_extents *= s;
    if (seg.shape.type == ShapeType::cylinder)
      for (int a = 0; a < 3; ++a)
        if (a != seg.shape.axis) seg.shape.half_extents[a] *= width;
    seg.lambda = seg.shape.second_moments();
  }
  for (Joint& J : out.joints) {
    J.a_head *= s;
    J.a_tail *= s;
  }
  for (Site& site : out.sites) site.offset *= s;
  out.compute_rest_centers(model.rest_centers[model.root]);
  out.validate();
  return out;
}

// `pose` of model `from` carried over to `to` (the same body at another
// scale): the same joint angles and root turn, the lowest point on the hull's floor.
Pose replaced(const Model& from, const Model& to, const Pose& pose, const Hull& hull) {
  Pose p = forward_kinematics(to, joint_angles(from, pose));
  const double dz = hull.min.z() - 0.5 * hull.voxel - z_range(to, p).first;
  for (int i = 0; i < to.num_segments(); ++i) {
    p.components[i].mu.z() += dz;
    p.components[i].pi = pose.components[i].pi;
  }
  return p;
}

std::string describe_hull(const Hull& h, std::size_t points) {
  char s[256];
  std::snprintf(s, sizeof s, "%zu voxels, %.2f m tall (z %.2f..%.2f), %.2f x %.2f m across", points, h.height(),
                h.min.z(), h.max.z(), h.max.x() - h.min.x() + h.voxel, h.max.y() - h.min.y() + h.voxel);
  return s;
}

void check_hull(const Hull& h, std::size_t points, const std::string& frame, const AutoInitOptions& o) {
  char limits[160];
  std::snprintf(limits, sizeof limits, " (a body is %.1f-%.1f m tall and at most %.1f m across)", o.min_height,
                o.max_height, o.max_width);
  const double width = std::max(h.max.x() - h.min.x(), h.max.y() - h.min.y()) + h.voxel;
  if (h.height() < o.min_height)
    throw InputError(frame,
                     "automatic initialisation: hull far too small for a body: " + describe_hull(h, points) + limits);
  if (h.height() > o.max_height || width > o.max_width)
    throw InputError(frame, "automatic initialisation: hull far too large for one body: " + describe_hull(h, points) +
                                limits + "; crop the capture volume (carve --bounds) or check the silhouettes");
}

AutoInit initialise(const Model& model, const std::vector<PointSet>& frames, const std::vector<std::string>& names,
                    const AutoInitOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string why;
  if (!supports_auto_init(model, &why)) throw OptionError(why);
  if (const std::string bad = options.validate(); !bad.empty()) throw OptionError("auto-init options: " + bad);
  const PointSet& first = frames.front();
  const Hull hull = measure(first);
  check_hull(hull, first.size(), names.front(), options);

  AutoInit out;
  AutoInitReport& r = out.report;
  r.points = first.size();
  std::vector<double> heights;
  for (const PointSet& p : frames) heights.push_back(measure(p).height());
  std::nth_element(heights.begin(), heights.begin() + heights.size() / 2, heights.end());
  r.hull_height = heights[heights.size() / 2];
  r.model_height = rest_height(model);
  r.subject_height = options.subject_height;  // validate(): only with scale_lengths
  r.scale = !options.scale_lengths ? 1.0
            : r.subject_height > 0 ? r.subject_height / r.model_height
                                   : r.hull_height / r.model_height;
  out.model = r.scale == 1.0 ? model : scaled_model(model, r.scale);

  const Search search(out.model, options);
  const PointSet sample = subsample(first, options.search_points);
  std::vector<Candidate> all = search.hypotheses(sample, hull);
  r.hypotheses = all.size();
  for (Candidate& c : all) search.score(c, sample, options.search_iterations);
  const auto by_score = [](const Candidate& a, const Candidate& b) { return a.info.score > b.info.score; };
  std::sort(all.begin(), all.end(), by_score);
  all.resize(std::min<std::size_t>(all.size(), static_cast<std::size_t>(options.refine)));
  for (Candidate& c : all) search.score(c, first, options.refine_iterations);
  std::sort(all.begin(), all.end(), by_score);

  // Front/back: the best against the best facing the other way (or the best turned).
  search.refine_limbs(all.front(), first);
  // Size: the hull's height over the model's rest height is only a first
  // guess, for a bent body (a runner's knees, a lean) is shorter than its rest
  // height (the run's first hulls: 1.54 m, 0.92 from the height alone, where 1.0
  // tracks), and a carved hull is wider than the body (a voxel's width on every
  // side, ghost volumes beside the torso), which biases a size found by the fit
  // towards too long a body when widths follow lengths. So length and width
  // factors are searched apart, by coordinate ascent on the score (width at the
  // height's length, then length at that width, then width again) over the
  // `scale_candidates` best hypotheses re-placed at each size; then every kept
  // hypothesis is re-placed at the chosen size.
  if (options.scale_lengths && (!options.scale_factors.empty() || !options.width_factors.empty())) {
    const double base = r.scale;
    const std::size_t tried = std::min<std::size_t>(all.size(), static_cast<std::size_t>(options.scale_candidates));
    const auto evaluate = [&](double s, double w) {
      for (const auto& done : r.scale_scores)  // a size scored already (the fall-back below) is not scored again
        if (done.scale == s && done.width == w) return done.score;
      const Model m = scaled_model(model, s, w);
      const Search at(m, options);
      AutoInitHypothesis top;
      top.score = -std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k < tried; ++k) {
        Candidate c = all[k];
        c.pose = replaced(out.model, m, c.pose, hull);
        at.score(c, first, options.refine_iterations);
        if (c.info.score > top.score) top = c.info;
      }
      r.scale_scores.push_back({s, w, top.score, top.objective_per_point, top.explained});
      return top.score;
    };
    double best_s = base, best_w = 1, best_score = -std::numeric_limits<double>::infinity();
    const auto sweep = [&](bool widths) {
      const std::vector<double>& factors = widths ? options.width_factors : options.scale_factors;
      const double s0 = best_s, w0 = best_w;
      for (const double f : factors) {
        const double s = widths ? s0 : base * f, w = widths ? f : w0;
        if (s == s0 && w == w0 && best_score > -std::numeric_limits<double>::infinity()) continue;  // scored already
        if (const double score = evaluate(s, w); score > best_score) {
          best_score = score;
          best_s = s;
          best_w = w;
        }
      }
      // A width best at the grid's top is followed on up, step by step, while
      // the score rises: in a hull fatter than the grid allows, longer
      // segments would fill it instead (a walk's hull 2.4 times its own, its
      // masks grown by 2 pixels: lengths x1.18 at widths x1.8, where x1.02 is
      // right; docs/measurements.md, "Fat hulls with truth").
      if (!widths || factors.size() < 2) return;
      const double top = *std::max_element(factors.begin(), factors.end());
      const double step = top - factors[factors.size() - 2];
      if (!(step > 0) || best_w < top) return;
      for (double w = best_w + step; w <= kMaxWidthFactor + 1e-9; w += step) {
        const double score = evaluate(best_s, w);
        if (!(score > best_score)) break;
        best_score = score;
        best_w = w;
      }
    };
    sweep(true);
    if (!(r.subject_height > 0)) {  // a given height sets the lengths; only the widths are searched
      sweep(false);
      sweep(true);
    }
    // A size at the edge of what is searched was not measured: the score
    // would have taken a larger one. Lengths at the longest tried with widths
    // at the widest say the hull is no body's shape at all (fragments a longer,
    // fatter body only reaches further into, or ghost volumes), so the lengths
    // fall back to the hull's height, the first scale, where the widths are
    // searched again. (Lengths alone at the edge, the widths inside, can be a
    // body bent far below its height: those are kept.) On the rendered clips
    // the choice lies inside (lengths up to x1.06 of the height's, widths up
    // to x1.8) and nothing changes; the real footage's median masks, which
    // miss the torso and the standing leg, ended at x1.15 and x3.0 (a 2.05 m
    // body in a 1.78 m hull; docs/auto-init.md).
    const double longest = options.scale_factors.empty()
                               ? 1.0
                               : *std::max_element(options.scale_factors.begin(), options.scale_factors.end());
    const bool lengths_at_edge = options.scale_factors.size() > 1 && best_s >= base * longest * (1 - 1e-9);
    const double edge_s = best_s, edge_w = best_w;
    const bool widths_at_edge = best_w >= kMaxWidthFactor - 1e-9;
    const bool fall_back = lengths_at_edge && widths_at_edge && !(r.subject_height > 0) && longest > 1 + 1e-9;
    if (fall_back) {
      best_s = base;
      best_w = 1;
      best_score = -std::numeric_limits<double>::infinity();
      sweep(true);
    }
    r.width_scale = best_w;
    std::string edge;
    char text[200];
    if (lengths_at_edge) {
      std::snprintf(text, sizeof text, "the longest segments it tries (x%.3f: a %.2f m body in a %.2f m tall hull)",
                    edge_s, edge_s * r.model_height, r.hull_height);
      edge = text;
    }
    if (widths_at_edge) {
      std::snprintf(text, sizeof text, "the widest cylinders it tries (x%.2f)", edge_w);
      edge += (edge.empty() ? "" : " and ") + std::string(text);
    }
    std::string taken;
    if (fall_back) {
      std::snprintf(text, sizeof text, ", so the segment lengths are the hull height's instead (x%.3f: a %.2f m body)",
                    best_s, best_s * r.model_height);
      taken = text;
    }
    if (!edge.empty())
      r.warnings.push_back(
          "the size search ended at its limit, " + edge +
          ": this hull does not show the body's size (masks that miss parts of the body, or ghost "
          "volumes)" +
          taken + "; the start" +
          std::string(lengths_at_edge ? " and the segment lengths are guesses" : " is a guess") +
          "; look at the model over the images (kcgmm render --cameras ... --images ...)" +
          std::string(r.subject_height > 0 ? " or" : ", give the subject's height (--subject-height) or") +
          " start from joints (--init)");
    const double track_w = options.keep_widths ? best_w : 1.0;
    if (best_s != r.scale || track_w != 1) {
      const Model m = scaled_model(model, best_s, track_w);
      for (Candidate& c : all) c.pose = replaced(out.model, m, c.pose, hull);
      r.scale = best_s;
      out.model = m;
      for (Candidate& c : all) search.score(c, first, options.refine_iterations);
      std::sort(all.begin(), all.end(), by_score);
    }
  }
  // The choice, by the motion: every refined hypothesis — and the best one
  // turned 180 deg, when none faces the other way — is tracked over the motion
  // frames, and the largest summed objective wins. One frame's score cannot
  // tell an arm hanging beside the torso from one lying in a ghost volume
  // behind it (the capture sample: 0.014 per point apart, the wrong one ahead);
  // over the following frames the ghost's arm fits worst of the six. The same
  // track settles front and back (a knee and an elbow bend one way only, the
  // feet point forward, the head sits forward of the neck).
  const auto opposite = [](const Candidate& a, const Candidate& b) {
    return angle_between_deg(a.info.facing_deg, b.info.facing_deg) > 90;
  };
  const auto turned = [&](const Candidate& c) {
    Candidate t;
    t.pose = detail::turned_about_vertical(c.pose, out.model.root, kPi);
    t.info.name = c.info.name + ", turned 180 deg";
    t.info.yaw_deg = std::remainder(c.info.yaw_deg + 180, 360.0);
    search.score(t, first, options.refine_iterations);
    return t;
  };
  if (std::none_of(all.begin() + 1, all.end(), [&](const Candidate& c) { return opposite(c, all.front()); }))
    all.push_back(turned(all.front()));
  std::vector<double> motion(all.size());
  std::size_t chosen = 0;
  for (std::size_t k = 0; k < all.size(); ++k) {
    motion[k] = search.track_objective(all[k].pose, frames);
    if (motion[k] > motion[chosen]) chosen = k;
  }
  // The report's other way: the best of those facing away from the choice (the
  // choice turned, when none does).
  std::size_t flipped = all.size();
  for (std::size_t k = 0; k < all.size(); ++k)
    if (opposite(all[k], all[chosen]) && (flipped == all.size() || motion[k] > motion[flipped])) flipped = k;
  if (flipped == all.size()) {
    all.push_back(turned(all[chosen]));
    motion.push_back(search.track_objective(all.back().pose, frames));
  }
  // The hull against the body it was sized for (its own widths).
  const double voxel = first.voxel_size;
  r.hull_volume = voxel > 0 ? double(first.size()) * voxel * voxel * voxel : 0.0;
  for (const Segment& seg : (r.scale == 1.0 ? model : scaled_model(model, r.scale)).segments)
    r.body_volume += seg.shape.volume();
  if (r.hull_volume > kFatHullRatio * r.body_volume && r.body_volume > 0) {
    char text[400];
    std::snprintf(text, sizeof text,
                  "the hull holds %.3f m^3, %.1f times the %.3f m^3 of a %.2f m body: more than the ghost volumes of "
                  "four cameras or more give (the shared clips' hulls hold 1.1-1.6 times the body, the real "
                  "footage's up to 2.7), so most of it is not the body (too few cameras, or masks much larger than "
                  "the subject); the start is a guess",
                  r.hull_volume, r.hull_volume / r.body_volume, r.body_volume, r.scale * r.model_height);
    r.warnings.push_back(text);
  }
  const Candidate& best = all[chosen];
  const Candidate& other = all[flipped];
  r.motion_frames = frames.size();
  r.motion_objective_chosen = motion[chosen];
  r.motion_objective_flipped = motion[flipped];
  r.candidates_tracked = motion.size();
  r.chosen = best.info;
  r.flipped = other.info;
  out.pose = best.pose;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace

std::string AutoInitOptions::validate() const {
  if (!(yaw_step_deg > 0 && yaw_step_deg <= 180)) return "yaw_step_deg must be in (0, 180]";
  if (search_iterations < 1 || refine_iterations < 1) return "search_iterations and refine_iterations must be >= 1";
  if (refine < 1) return "refine must be >= 1";
  if (motion_frames < 1) return "motion_frames must be >= 1";
  if (!(min_height > 0 && max_height > min_height && max_width > 0))
    return "need 0 < min_height < max_height, max_width > 0";
  if (!std::isfinite(explained_weight)) return "explained_weight must be finite";
  for (const double f : scale_factors)
    if (!(f >= 0.5 && f <= 2)) return "scale_factors must be in [0.5, 2]";
  if (!(subject_height == 0 || (subject_height >= min_height && subject_height <= max_height))) {
    char s[160];
    std::snprintf(s, sizeof s, "subject_height must be 0 (unknown) or a body's height, %.1f-%.1f m (got %g)",
                  min_height, max_height, subject_height);
    return s;
  }
  if (subject_height != 0 && !scale_lengths) return "subject_height sizes the model: it needs scale_lengths";
  for (const double f : width_factors)
    if (!(f >= 0.5 && f <= kMaxWidthFactor)) return "width_factors must be in [0.5, 3]";
  if (scale_candidates < 1) return "scale_candidates must be >= 1";
  return em.validate();
}

bool supports_auto_init(const Model& model, std::string* why) {
  std::string missing;
  for (const char* name : kBodySegments)
    if (model.segment_index(name) < 0) missing += std::string(missing.empty() ? "" : ", ") + name;
  if (missing.empty() && model.segments[model.root].name == "torso") return true;
  if (why)
    *why =
        "automatic initialisation needs a human body model (segments torso as the root, head, left_/right_ "
        "upper_arm, lower_arm, thigh, shin, e.g. 'body'); model '" +
        model.name + "' lacks " + (missing.empty() ? std::string("a torso root") : missing) +
        ": give --init with a start pose";
  return false;
}

AutoInit auto_initialize(const Model& model, const FrameSource& source, std::size_t first,
                         const AutoInitOptions& options) {
  std::string why;
  if (!supports_auto_init(model, &why)) throw OptionError(why);
  if (const std::string bad = options.validate(); !bad.empty()) throw OptionError("auto-init options: " + bad);
  std::vector<PointSet> frames;
  std::vector<std::string> names;
  std::size_t start = source.size(), skipped = 0;
  for (std::size_t k = first; k < source.size() && frames.size() < static_cast<std::size_t>(options.motion_frames);
       ++k) {
    PointSet p = source.load(k);
    if (p.empty()) {
      if (frames.empty()) ++skipped;
      continue;
    }
    if (frames.empty()) start = k;
    frames.push_back(std::move(p));
    names.push_back(source.name(k));
  }
  if (frames.empty())
    throw InputError(first < source.size() ? source.name(first) : std::string("<frames>"),
                     "automatic initialisation: no voxels in any of the " +
                         std::to_string(source.size() - std::min(first, source.size())) + " frames from this one on");
  AutoInit out = initialise(model, frames, names, options);
  out.report.frame = start;
  out.report.skipped_empty = skipped;
  return out;
}

AutoInit auto_initialize(const Model& model, const PointSet& points, const AutoInitOptions& options) {
  if (points.empty()) throw InputError(points.source, "automatic initialisation: the frame has no voxels");
  return initialise(model, {points}, {points.source}, options);
}

std::string describe(const AutoInitReport& r) {
  char s[1024];
  std::string given;
  if (r.subject_height > 0) {
    std::snprintf(s, sizeof s, " (the subject's height given, %.2f m)", r.subject_height);
    given = s;
  }
  std::string volumes;
  if (r.hull_volume > 0 && r.body_volume > 0) {
    std::snprintf(s, sizeof s, " (%.3f m^3, %.2f times the body's %.3f)", r.hull_volume, r.hull_volume / r.body_volume,
                  r.body_volume);
    volumes = s;
  }
  std::snprintf(
      s, sizeof s,
      "auto-init: frame %zu (%zu empty skipped), %zu voxels%s, hull %.2f m tall, model %.2f m: lengths x%.3f%s "
      "(widths x%.2f fit the hull best); "
      "%zu hypotheses in %.2f s\n"
      "auto-init: chosen '%s' facing %.0f deg, score %.4f (objective %.4f per point, %.1f %% explained); "
      "chosen by the motion over %zu frames of %zu candidates: summed objective %.6g vs %.6g for the best "
      "facing the other way, '%s' facing %.0f deg",
      r.frame, r.skipped_empty, r.points, volumes.c_str(), r.hull_height, r.model_height, r.scale, given.c_str(),
      r.width_scale, r.hypotheses, r.seconds, r.chosen.name.c_str(), r.chosen.facing_deg, r.chosen.score,
      r.chosen.objective_per_point, 100 * r.chosen.explained, r.motion_frames, r.candidates_tracked,
      r.motion_objective_chosen, r.motion_objective_flipped, r.flipped.name.c_str(), r.flipped.facing_deg);
  std::string out = s;
  if (!r.scale_scores.empty()) {
    out += "\nauto-init: size by score:";
    for (const auto& [scale, width, score, objective, explained] : r.scale_scores) {
      std::snprintf(s, sizeof s, " x%.3f/w%.2f %.4f (%.4f + %.3f)%s", scale, width, score, objective, explained,
                    scale == r.scale && width == r.width_scale ? " best" : "");
      out += s;
    }
  }
  for (const std::string& w : r.warnings) out += "\nauto-init: warning: " + w;
  return out;
}

}  // namespace kcgmm
