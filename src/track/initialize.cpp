#include "track/body_hypotheses.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/core/initialize.hpp>

#include <Eigen/Cholesky>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace kcgmm {

namespace {

// The pose of (root rotation vector ω, root translation, angles), packed in x.
struct Packing {
  const Model& model;
  int size() const { return model.degrees_of_freedom(); }

  JointAngles unpack(const JointAngles& base, const Eigen::VectorXd& x) const {
    JointAngles q = base;
    q.root_rotation = base.root_rotation * so3::exp(x.segment<3>(0));
    q.root_center = base.root_center + x.segment<3>(3);
    int k = 6;
    for (auto& a : q.angles)
      for (double& v : a) v += x[k++];
    return q;
  }
};

std::vector<std::pair<std::string, Vec3>> matched(const Model& model, const std::map<std::string, Vec3>& targets) {
  std::vector<std::pair<std::string, Vec3>> out;
  const auto names = named_points(model, rest_pose(model));
  for (const auto& [name, p] : targets)
    if (names.count(name)) out.emplace_back(name, p);
  return out;
}

Eigen::VectorXd residual(const Model& model, const JointAngles& q, const std::vector<std::pair<std::string, Vec3>>& m) {
  const auto points = named_points(model, forward_kinematics(model, q));
  Eigen::VectorXd r(3 * m.size());
  for (std::size_t i = 0; i < m.size(); ++i) r.segment<3>(3 * i) = points.at(m[i].first) - m[i].second;
  return r;
}

// Every left/right pair of limbs: a joint left_X on a segment without a side
// and its partner right_X on the same one (the shoulders, the hips), with the
// names of the points (joints and sites) of both limbs: the segments below each.
struct LimbPairNames {
  std::string name;  // X
  std::vector<std::string> points;
};

std::vector<LimbPairNames> limb_pair_names(const Model& model) {
  std::vector<LimbPairNames> out;
  for (int j = 0; j < model.num_joints(); ++j) {
    const Joint& J = model.joints[j];
    const std::string& head = model.segments[J.head].name;
    if (J.name.rfind("left_", 0) != 0 || swap_side(head) != head) continue;
    const int partner = model.joint_index(swap_side(J.name));
    if (partner < 0 || model.joints[partner].head != J.head) continue;
    std::vector<bool> moved(model.num_segments(), false);
    for (int root : {j, partner})
      for (int i : detail::segments_below(model, root)) moved[i] = true;
    LimbPairNames pair{J.name.substr(5), {}};
    for (const Joint& K : model.joints)
      if (moved[K.tail]) pair.points.push_back(K.name);
    for (const Site& S : model.sites)
      if (S.segment >= 0 && moved[S.segment]) pair.points.push_back(S.name);
    out.push_back(std::move(pair));
  }
  return out;
}

// An init's exchanged pair is taken when the joints fit this much better.
constexpr double kExchangedGain = 0.02;   // m: the RMS at least this much lower
constexpr double kExchangedShare = 0.75;  // and below this share of the RMS as given

}  // namespace

Pose pose_from_points(const Model& model, const std::map<std::string, Vec3>& targets, PointFitReport* report) {
  const auto m = matched(model, targets);
  if (m.size() < 3)
    throw OptionError("initialisation needs at least 3 joint or site names of model '" + model.name + "', got " +
                      std::to_string(m.size()));
  // Rigid start (Kabsch): rotate and translate the rest pose onto the targets.
  JointAngles q = zero_angles(model);
  const auto rest = named_points(model, forward_kinematics(model, q));
  Vec3 cr = Vec3::Zero(), ct = Vec3::Zero();
  for (const auto& [name, p] : m) {
    cr += rest.at(name);
    ct += p;
  }
  cr /= m.size();
  ct /= m.size();
  Mat3 H = Mat3::Zero();
  for (const auto& [name, p] : m) H += (rest.at(name) - cr) * (p - ct).transpose();
  Eigen::JacobiSVD<Mat3> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 D = Mat3::Identity();
  D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1 : 1;
  const Mat3 R = svd.matrixV() * D * svd.matrixU().transpose();
  q.root_rotation = R;
  q.root_center = R * (q.root_center - cr) + ct;

  // Levenberg–Marquardt with forward-difference Jacobians (a few dozen unknowns).
  const Packing pack{model};
  const int n = pack.size();
  Eigen::VectorXd r = residual(model, q, m);
  double cost = r.squaredNorm(), lambda = 1e-3;
  int it = 0;
  for (; it < 100; ++it) {
    Eigen::MatrixXd J(r.size(), n);
    const double h = 1e-7;
    for (int k = 0; k < n; ++k) {
      Eigen::VectorXd dx = Eigen::VectorXd::Zero(n);
      dx[k] = h;
      J.col(k) = (residual(model, pack.unpack(q, dx), m) - r) / h;
    }
    const Eigen::MatrixXd JtJ = J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * r;
    // A small ridge keeps angles the targets do not determine (e.g. a twist) at rest.
    bool improved = false;
    for (int tries = 0; tries < 10; ++tries) {
      Eigen::MatrixXd A = JtJ;
      A.diagonal().array() += lambda * (JtJ.diagonal().array() + 1e-6);
      const Eigen::VectorXd dx = A.ldlt().solve(-g);
      const JointAngles trial = pack.unpack(q, dx);
      const Eigen::VectorXd rt = residual(model, trial, m);
      if (rt.allFinite() && rt.squaredNorm() < cost) {
        improved = cost - rt.squaredNorm() > 1e-14 * std::max(cost, 1e-30);
        q = trial;
        r = rt;
        cost = rt.squaredNorm();
        lambda = std::max(lambda / 3, 1e-9);
        break;
      }
      lambda *= 10;
    }
    if (!improved) break;
  }
  if (report) {
    report->rms_error = std::sqrt(cost / m.size());
    report->matched = m.size();
    report->iterations = it;
  }
  return forward_kinematics(model, q);
}

Pose initial_pose(const Model& model, const PoseRecord& record, const std::string& file) {
  if (!needs_joint_fit(model, record)) return pose_from_record(model, record, file);
  try {
    return pose_from_points(model, record.joints);
  } catch (const OptionError& e) {
    throw InputError(file,
                     std::string("cannot place model '") + model.name + "' from the init file's joints: " + e.what());
  }
}

std::vector<ExchangedSides> exchanged_sides(const Model& model, std::map<std::string, Vec3>& joints) {
  // The RMS distance of the joints from the model fitted to them, its lengths
  // first scaled to them (another body's proportions).
  const auto rms = [&](const std::map<std::string, Vec3>& targets) {
    try {
      PointFitReport report;
      pose_from_points(calibrate_lengths(model, targets), targets, &report);
      return report.rms_error;
    } catch (const OptionError&) {
      return std::numeric_limits<double>::infinity();
    }
  };
  const std::vector<LimbPairNames> pairs = limb_pair_names(model);
  if (pairs.empty() || pairs.size() > 4) return {};
  // Every subset of the pairs exchanged: one pair's labels decide how the
  // torso turns, and so how well the others fit (the arms exchanged, the hips
  // fit better exchanged too, with the body turned round).
  const double given = rms(joints);
  double best = given;
  unsigned best_set = 0;
  std::map<std::string, Vec3> best_joints;
  for (unsigned set = 1; set < (1u << pairs.size()); ++set) {
    std::map<std::string, Vec3> renamed;
    bool any = false;
    for (const auto& [name, p] : joints) {
      bool in = false;
      for (std::size_t k = 0; k < pairs.size(); ++k)
        in = in || ((set >> k & 1u) &&
                    std::find(pairs[k].points.begin(), pairs[k].points.end(), name) != pairs[k].points.end());
      any = any || in;
      renamed[in ? swap_side(name) : name] = p;
    }
    if (!any) continue;
    const double r = rms(renamed);
    if (r < best) best = r, best_set = set, best_joints = std::move(renamed);
  }
  if (best_set == 0 || !(given - best > kExchangedGain && best < kExchangedShare * given)) return {};
  std::vector<ExchangedSides> out;
  for (std::size_t k = 0; k < pairs.size(); ++k)
    if (best_set >> k & 1u) out.push_back({pairs[k].name, given, best});
  joints = std::move(best_joints);
  return out;
}

std::string describe(const Model& model, const CalibrationReport& report) {
  std::string scales;
  for (int i = 0; i < model.num_segments() && i < static_cast<int>(report.scale.size()); ++i)
    if (report.scale[i] != 1.0)
      scales += " " + model.segments[i].name + " " + std::to_string(report.scale[i]).substr(0, 5);
  return "segment lengths calibrated to the init joints:" + (scales.empty() ? std::string(" unchanged") : scales);
}

std::string describe(const ExchangedSides& e, const std::string& file) {
  char fits[160];
  std::snprintf(fits, sizeof fits, "%.1f cm RMS as given, %.1f cm with them exchanged", 100 * e.rms_given,
                100 * e.rms_exchanged);
  return file + ": the init's limbs below left_" + e.pair + " and right_" + e.pair +
         " are exchanged: its joints fit the model " + fits + ", so they are taken exchanged";
}

StartingPoint starting_point(const Model& model, const PoseRecord& given, const std::string& file, bool calibrate,
                             bool check_sides) {
  StartingPoint out{model, Pose{}, std::nullopt, {}, {}, {}};
  PoseRecord init = given;
  if (check_sides && needs_joint_fit(model, init)) out.exchanged = exchanged_sides(model, init.joints);
  if (calibrate && needs_joint_fit(model, init)) {
    CalibrationReport report;
    out.model = calibrate_lengths(model, init.joints, {}, &report);
    out.calibration = std::move(report);
  }
  out.pose = initial_pose(out.model, init, file);
  if (needs_joint_fit(model, init)) out.joints = init.joints;
  return out;
}

StartingPoint starting_point_from_file(const Model& model, const std::string& file, bool calibrate, bool check_sides,
                                       std::size_t convention_frames) {
  if (convention_frames <= 1) return starting_point(model, read_pose_file(file), file, calibrate, check_sides);
  std::vector<PoseRecord> records;
  try {
    records = read_poses(file);
  } catch (const InputError& e) {
    throw InputError(file, "an init of several frames needs JSON lines, one pose record per frame: " + e.reason());
  }
  if (records.empty()) throw InputError(file, "empty file (expected JSON lines of pose records)");
  StartingPoint out = starting_point(model, records.front(), file, calibrate, check_sides);
  if (out.joints.empty()) return out;  // a pose of the model: the model's convention
  const long first = records.front().frame;
  for (std::size_t i = 1; i < records.size(); ++i) {
    const PoseRecord& r = records[i];
    if (r.joints.empty() || r.frame <= first || r.frame - first >= static_cast<long>(convention_frames)) continue;
    std::map<std::string, Vec3> joints = r.joints;
    if (check_sides) exchanged_sides(model, joints);
    out.later_joints[static_cast<std::size_t>(r.frame - first)] = std::move(joints);
  }
  return out;
}

}  // namespace kcgmm
