#include <kcgmm/core/error.hpp>
#include <kcgmm/core/kinematics.hpp>
#include <kcgmm/core/model_file.hpp>
#include <kcgmm/core/pose.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>
#include <string>

using namespace kcgmm;

namespace {

// A small valid model using every kind of shape, joint and key. Error tests
// below break one thing in it at a time.
const std::string kValid = R"(kcgmm_model: 1
name: chain
description: a test chain
units: metres
root: base
root_center: [0.1, -0.2, 0.3]
defaults: {sigma_position: 0.002, sigma_axis: 0.03}
segments:
  - name: base
    shape: {type: box, size: [0.2, 0.1, 0.05]}
  - name: a
    shape: {type: cylinder, axis: z, length: 0.08, radii: [0.015, 0.012]}
  - name: b
    shape: {type: cylinder, axis: y, length: 0.06, radius: 0.01}
  - name: c
    shape: {type: ellipsoid, semi_axes: [0.01, 0.02, 0.03]}
joints:
  - name: j_spherical
    type: spherical
    head: base
    tail: a
    head_anchor: [0.1, 0, 0.025]
    tail_anchor: [0, 0, -0.04]
    range_deg: [[-10, 20], [-30, 40], [-50, 60]]
  - name: j_hardy_spicer
    type: hardy_spicer
    head: a
    tail: b
    head_anchor: [0, 0, 0.04]
    tail_anchor: [0, -0.03, 0]
    axes: [[1, 0, 0], [0, 0, 1]]
    range_deg: [[-20, 90], [-25, 25]]
    sigma_position: 0.005
  - name: j_revolute
    type: revolute
    head: b
    tail: c
    head_anchor: [0, 0.03, 0]
    tail_anchor: [0, -0.02, 0]
    axis: [1, 0, 0]
    range_deg: [[0, 110]]
    sigma_axis: 0.04
sites:
  - {name: tip, segment: c, offset: [0, 0.02, 0]}
  - {name: a, segment: a}
)";

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "test bug: '" << from << "' not in the text";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// 1-based line of the first occurrence of `marker` (found independently of yaml-cpp).
int line_of(const std::string& text, const std::string& marker) {
  const auto at = text.find(marker);
  EXPECT_NE(at, std::string::npos) << "test bug: '" << marker << "' not in the text";
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
}

// Parsing `text` fails with an InputError naming bad.yaml, `line` and `reason`.
void expect_error(const std::string& text, int line, const std::string& reason) {
  try {
    parse_model(text, "bad.yaml");
    ADD_FAILURE() << "accepted a model that should fail with: " << reason;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "bad.yaml");
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_NE(e.reason().find(reason), std::string::npos) << "message: " << e.what() << "\nexpected: " << reason;
    const std::string prefix = line > 0 ? "bad.yaml:" + std::to_string(line) + ": " : "bad.yaml: ";
    EXPECT_EQ(std::string(e.what()).rfind(prefix, 0), 0u) << e.what();
  }
}

// Replace `from` by `to` and expect an error at the line where `to` (or `at`) now stands.
void expect_edit_error(const std::string& from, const std::string& to, const std::string& reason,
                       const std::string& at = "") {
  const std::string text = replace(kValid, from, to);
  expect_error(text, line_of(text, at.empty() ? to : at), reason);
}

double constraint_residual(const Model& m, const Pose& p) {
  double worst = 0;
  for (const Joint& J : m.joints) {
    const auto& h = p.components[J.head];
    const auto& t = p.components[J.tail];
    worst = std::max(worst, (h.mu + h.R * J.a_head - t.mu - t.R * J.a_tail).norm());  // c_s, eq. 2
    if (J.type == JointType::hardy_spicer) worst = std::max(worst, std::abs((h.R * J.q_head).dot(t.R * J.q_tail)));
    if (J.type == JointType::revolute) worst = std::max(worst, (h.R * J.q_head - t.R * J.q_tail).norm());
  }
  return worst;
}

Vec3 point(const Model& m, const Pose& p, const std::string& name) { return named_points(m, p).at(name); }

// Forward kinematics with one joint angle set (degrees), all others zero.
Pose bend(const Model& m, const std::string& joint, int dof, double degrees) {
  JointAngles q = zero_angles(m);
  const int j = m.joint_index(joint);
  EXPECT_GE(j, 0) << joint;
  q.angles.at(j).at(dof) = degrees * std::numbers::pi / 180.0;
  return forward_kinematics(m, q);
}

const double deg = std::numbers::pi / 180.0;

}  // namespace

// --- what a valid file gives ----------------------------------------------------

TEST(ModelFile, ValidFileFillsEveryField) {
  const Model m = parse_model(kValid, "chain.yaml");
  EXPECT_EQ(m.name, "chain");
  ASSERT_EQ(m.num_segments(), 4);
  ASSERT_EQ(m.num_joints(), 3);
  ASSERT_EQ(m.sites.size(), 2u);
  EXPECT_EQ(m.root, 0);
  EXPECT_EQ(m.degrees_of_freedom(), 6 + 3 + 2 + 1);

  // Shapes: box size is full sides; cylinder radii are the cross axes in order.
  EXPECT_EQ(m.segments[0].shape.type, ShapeType::box);
  EXPECT_TRUE(m.segments[0].shape.half_extents.isApprox(Vec3(0.1, 0.05, 0.025)));
  EXPECT_EQ(m.segments[1].shape.axis, 2);
  EXPECT_TRUE(m.segments[1].shape.half_extents.isApprox(Vec3(0.015, 0.012, 0.04)));
  EXPECT_EQ(m.segments[2].shape.axis, 1);
  EXPECT_TRUE(m.segments[2].shape.half_extents.isApprox(Vec3(0.01, 0.03, 0.01)));
  EXPECT_EQ(m.segments[3].shape.type, ShapeType::ellipsoid);
  // Λ from the solid's second moments: cylinder r²/4 across, L²/12 along.
  EXPECT_TRUE(m.segments[1].lambda.isApprox(Vec3(0.015 * 0.015 / 4, 0.012 * 0.012 / 4, 0.08 * 0.08 / 12)));
  EXPECT_TRUE(m.segments[0].lambda.isApprox(Vec3(0.2 * 0.2 / 12, 0.1 * 0.1 / 12, 0.05 * 0.05 / 12)));
  EXPECT_TRUE(m.segments[3].lambda.isApprox(Vec3(0.01 * 0.01 / 5, 0.02 * 0.02 / 5, 0.03 * 0.03 / 5)));

  const Joint& s = m.joints[0];
  EXPECT_EQ(s.type, JointType::spherical);
  EXPECT_EQ(s.head, 0);
  EXPECT_EQ(s.tail, 1);
  EXPECT_TRUE(s.a_head.isApprox(Vec3(0.1, 0, 0.025)));
  EXPECT_TRUE(s.a_tail.isApprox(Vec3(0, 0, -0.04)));
  ASSERT_EQ(s.range.size(), 3u);
  EXPECT_NEAR(s.range[2][0], -50 * deg, 1e-15);
  EXPECT_NEAR(s.range[2][1], 60 * deg, 1e-15);
  EXPECT_DOUBLE_EQ(s.sigma_position, 0.002);  // from defaults
  EXPECT_DOUBLE_EQ(s.sigma_axis, 0.03);

  const Joint& h = m.joints[1];
  EXPECT_EQ(h.type, JointType::hardy_spicer);
  EXPECT_TRUE(h.q_head.isApprox(Vec3::UnitX()));
  EXPECT_TRUE(h.q_tail.isApprox(Vec3::UnitZ()));
  EXPECT_DOUBLE_EQ(h.sigma_position, 0.005);  // overridden
  EXPECT_DOUBLE_EQ(h.sigma_axis, 0.03);

  const Joint& r = m.joints[2];
  EXPECT_EQ(r.type, JointType::revolute);
  EXPECT_EQ(r.q_head, r.q_tail);
  EXPECT_DOUBLE_EQ(r.sigma_axis, 0.04);

  EXPECT_EQ(m.sites[0].segment, 3);
  EXPECT_TRUE(m.sites[0].offset.isApprox(Vec3(0, 0.02, 0)));
  EXPECT_EQ(m.sites[1].name, "a");  // a site may share a segment's name
  EXPECT_EQ(m.sites[1].offset, Vec3::Zero());
}

TEST(ModelFile, RestCentersFollowTheJointsFromTheRootCenter) {
  const Model m = parse_model(kValid, "chain.yaml");
  ASSERT_EQ(m.rest_centers.size(), 4u);
  // By hand: tail = head + a_head − a_tail, rotations identity.
  const Vec3 base(0.1, -0.2, 0.3);
  const Vec3 a = base + Vec3(0.1, 0, 0.025) - Vec3(0, 0, -0.04);
  const Vec3 b = a + Vec3(0, 0, 0.04) - Vec3(0, -0.03, 0);
  const Vec3 c = b + Vec3(0, 0.03, 0) - Vec3(0, -0.02, 0);
  EXPECT_TRUE(m.rest_centers[0].isApprox(base));
  EXPECT_TRUE(m.rest_centers[1].isApprox(a));
  EXPECT_TRUE(m.rest_centers[2].isApprox(b));
  EXPECT_TRUE(m.rest_centers[3].isApprox(c));
}

TEST(ModelFile, RestCentersDoNotDependOnTheOrderJointsAreListed) {
  // Tail-first listing: the joint into c comes before the one that places b.
  std::string text = kValid;
  const auto js = text.find("  - name: j_hardy_spicer");
  const auto jr = text.find("  - name: j_revolute");
  const auto sites = text.find("sites:");
  const std::string hs = text.substr(js, jr - js), rv = text.substr(jr, sites - jr);
  text.replace(js, sites - js, rv + hs);
  const Model a = parse_model(kValid), b = parse_model(text);
  ASSERT_EQ(b.joints[1].name, "j_revolute");
  for (int i = 0; i < a.num_segments(); ++i) EXPECT_TRUE(a.rest_centers[i].isApprox(b.rest_centers[i])) << i;
}

TEST(ModelFile, OptionalKeysTakeTheirDefaults) {
  const std::string text = R"(kcgmm_model: 1
name: two
segments:
  - {name: second_listed_root, shape: {type: box, size: [1, 1, 1]}}
  - {name: child, shape: {type: box, size: [1, 1, 1]}}
joints:
  - {name: j, type: spherical, head: second_listed_root, tail: child, head_anchor: [0.5, 0, 0], tail_anchor: [-0.5, 0, 0]}
)";
  const Model m = parse_model(text);
  EXPECT_EQ(m.root, 0);  // the first segment
  EXPECT_TRUE(m.rest_centers[0].isZero());
  EXPECT_TRUE(m.rest_centers[1].isApprox(Vec3(1, 0, 0)));
  EXPECT_DOUBLE_EQ(m.joints[0].sigma_position, Joint().sigma_position);
  EXPECT_DOUBLE_EQ(m.joints[0].sigma_axis, Joint().sigma_axis);
  EXPECT_TRUE(m.joints[0].range.empty());
  EXPECT_TRUE(m.sites.empty());
}

TEST(ModelFile, RootNeedNotBeListedFirst) {
  const std::string text = R"(kcgmm_model: 1
name: two
root: hub
segments:
  - {name: leaf, shape: {type: box, size: [1, 1, 1]}}
  - {name: hub, shape: {type: box, size: [1, 1, 1]}}
joints:
  - {name: j, type: spherical, head: hub, tail: leaf, head_anchor: [0, 0.5, 0], tail_anchor: [0, -0.5, 0]}
)";
  const Model m = parse_model(text);
  EXPECT_EQ(m.root, 1);
  EXPECT_TRUE(m.rest_centers[0].isApprox(Vec3(0, 1, 0)));
}

TEST(ModelFile, NearlyUnitAxesAreNormalisedAndMadePerpendicular) {
  std::string text = replace(kValid, "axis: [1, 0, 0]", "axis: [1.0008, 0, 0]");
  text = replace(text, "axes: [[1, 0, 0], [0, 0, 1]]", "axes: [[0, 0.9995, 0], [0.0007, 0, 1]]");
  const Model m = parse_model(text);
  EXPECT_NEAR(m.joints[2].q_head.norm(), 1.0, 1e-15);
  EXPECT_EQ(m.joints[2].q_head, m.joints[2].q_tail);
  EXPECT_NEAR(m.joints[1].q_head.norm(), 1.0, 1e-15);
  EXPECT_NEAR(m.joints[1].q_tail.norm(), 1.0, 1e-15);
  EXPECT_TRUE(m.joints[1].q_head.isApprox(Vec3::UnitY()));
  EXPECT_LT(std::abs(m.joints[1].q_head.dot(m.joints[1].q_tail)), 1e-15);
}

// --- each kind of error: file, line, reason ---------------------------------------

TEST(ModelFileErrors, YamlSyntaxErrorNamesTheLine) {
  const std::string text = replace(kValid, "name: chain\n", "name: chain\n  oops: 1\n");
  expect_error(text, line_of(text, "  oops"), "YAML syntax error");
  const std::string tab = replace(kValid, "units: metres\n", "units: metres\n\tbad: 1\n");
  expect_error(tab, line_of(tab, "\tbad"), "YAML syntax error");
}

TEST(ModelFileErrors, DocumentMustBeOneMapping) {
  expect_error("", 0, "empty model file");
  expect_error("# only a comment\n", 0, "empty model file");
  expect_error("- a\n- b\n", 1, "must be a YAML mapping");
  expect_error(kValid + "---\nkcgmm_model: 1\n", line_of(kValid + "---\nkcgmm_model: 1\n", "---") + 1,
               "one YAML document");
  // yaml-cpp's LoadAll looped forever, a null document more each time, on a
  // stray top-level token (fuzz_model; a file of just "," took 9 GB in 30 s).
  expect_error(",", 1, "a token yaml-cpp cannot place");
  expect_error("name: x\n]\n", 2, "YAML syntax error");
}

TEST(ModelFileErrors, FormatVersionIsChecked) {
  expect_edit_error("kcgmm_model: 1", "kcgmm_model: 2", "unsupported model format version 2");
  expect_edit_error("kcgmm_model: 1", "kcgmm_model: one", "must be a finite number");
  const std::string text = replace(kValid, "kcgmm_model: 1\n", "");
  expect_error(text, 1, "missing the required key 'kcgmm_model'");
}

TEST(ModelFileErrors, UnknownKeysAreRejectedAtEveryLevel) {
  expect_edit_error("units: metres", "unit: metres", "unknown key 'unit' in the model");
  expect_edit_error("defaults: {sigma_position", "defaults: {sigma_pos: 1, sigma_position",
                    "unknown key 'sigma_pos' in defaults");
  expect_edit_error("  - name: b\n", "  - name: b\n    colour: red\n", "unknown key 'colour' in a segment",
                    "    colour");
  expect_edit_error("radius: 0.01}", "radius: 0.01, lenght: 2}", "unknown key 'lenght' in shape of segment 'b'",
                    "lenght");
  expect_edit_error("semi_axes: [0.01, 0.02, 0.03]}", "semi_axes: [0.01, 0.02, 0.03], axis: x}",
                    "unknown key 'axis' in shape of segment 'c'", "axis: x}");
  expect_edit_error("    sigma_axis: 0.04\n", "    sigma_axis: 0.04\n    stiffness: 3\n",
                    "unknown key 'stiffness' in a joint", "    stiffness");
  expect_edit_error("{name: tip, segment: c,", "{name: tip, segmnt: c, segment: c,", "unknown key 'segmnt' in a site");
}

TEST(ModelFileErrors, DuplicateKeysAreRejected) {
  expect_edit_error("    tail: a\n", "    tail: a\n    tail: b\n", "duplicate key 'tail' in a joint", "    tail: b");
}

TEST(ModelFileErrors, MissingRequiredFieldsNameTheEnclosingMapping) {
  expect_edit_error("name: chain\n", "", "missing the required key 'name'", "kcgmm_model");
  {
    const std::string text =
        replace(kValid, "  - name: a\n    shape: {type: cylinder, axis: z, length: 0.08, radii: [0.015, 0.012]}\n",
                "  - name: a\n");
    expect_error(text, line_of(text, "  - name: a\n"), "segment is missing the required key 'shape'");
  }
  expect_edit_error("    tail: a\n", "", "joint is missing the required key 'tail'", "  - name: j_spherical");
  expect_edit_error("    tail_anchor: [0, 0, -0.04]\n", "", "missing the required key 'tail_anchor'",
                    "  - name: j_spherical");
  expect_edit_error("    axes: [[1, 0, 0], [0, 0, 1]]\n", "", "missing the required key 'axes'",
                    "  - name: j_hardy_spicer");
  expect_edit_error("    axis: [1, 0, 0]\n", "", "missing the required key 'axis'", "  - name: j_revolute");
  expect_edit_error("axis: z, length: 0.08,", "length: 0.08,", "missing the required key 'axis'", "length: 0.08,");
  expect_edit_error("{type: ellipsoid, semi_axes: [0.01, 0.02, 0.03]}", "{type: ellipsoid}",
                    "missing the required key 'semi_axes'");
  expect_edit_error("{type: box, size: [0.2, 0.1, 0.05]}", "{size: [0.2, 0.1, 0.05]}",
                    "missing the required key 'type'");
  expect_edit_error("segments:\n", "segs:\n", "unknown key 'segs'");
  expect_error("kcgmm_model: 1\nname: x\n", 1, "the model is missing the required key 'segments'");
}

TEST(ModelFileErrors, WrongTypesAreRejected) {
  expect_edit_error("length: 0.08", "length: long", "cylinder length must be a finite number, not 'long'");
  expect_edit_error("length: 0.08", "length: [0.08]", "cylinder length must be a number, not a list");
  expect_edit_error("head_anchor: [0.1, 0, 0.025]", "head_anchor: [0.1, 0]",
                    "head_anchor of joint 'j_spherical' ([x, y, z]) must be a list of 3 numbers");
  expect_edit_error("head_anchor: [0.1, 0, 0.025]", "head_anchor: 0.1", "must be a list of 3 numbers");
  expect_edit_error("root_center: [0.1, -0.2, 0.3]", "root_center: [0.1, -0.2, .inf]", "must be a finite number");
  expect_edit_error("name: chain", "name: [chain]", "model name must be a text, not a list");
  expect_edit_error("name: chain", "name: 'two words'", "may contain only letters, digits");
  expect_error("kcgmm_model: 1\nname: x\nsegments: 3\n", 3, "segments must be a list, not a scalar");
  expect_error("kcgmm_model: 1\nname: x\nsegments: []\n", 3, "segments must have at least 1 entries");
  expect_edit_error("  - {name: tip, segment: c, offset: [0, 0.02, 0]}", "  - tip", "a site must be a mapping");
  expect_edit_error("radii: [0.015, 0.012]", "radii: [0.015, 0.012, 0.1]",
                    "cylinder radii must be a list of 2 numbers");
  expect_edit_error("axis: z, length", "axis: w, length", "cylinder axis must be x, y or z, not 'w'");
  expect_edit_error("units: metres", "units: millimetres", "units must be 'metres'");
}

TEST(ModelFileErrors, UnknownShapeAndJointTypes) {
  expect_edit_error("type: ellipsoid", "type: sphere", "unknown shape type 'sphere'");
  expect_edit_error("type: revolute", "type: prismatic", "unknown joint type 'prismatic'");
}

TEST(ModelFileErrors, SizesMustBePositive) {
  expect_edit_error("radius: 0.01", "radius: 0", "cylinder radius must be positive");
  expect_edit_error("length: 0.08", "length: -0.08", "cylinder length must be positive");
  expect_edit_error("radii: [0.015, 0.012]", "radii: [0.015, -0.012]", "cylinder radius must be positive");
  expect_edit_error("semi_axes: [0.01, 0.02, 0.03]", "semi_axes: [0.01, 0, 0.03]",
                    "ellipsoid semi-axis must be positive");
  expect_edit_error("size: [0.2, 0.1, 0.05]", "size: [0.2, -0.1, 0.05]", "box side must be positive");
  expect_edit_error("radius: 0.01", "radius: 0.01, radii: [0.01, 0.01]", "exactly one of 'radius'",
                    "{type: cylinder, axis: y");
}

TEST(ModelFileErrors, AxesMustBeUnitAndHardySpicerAxesPerpendicular) {
  expect_edit_error("axis: [1, 0, 0]", "axis: [2, 0, 0]",
                    "axis of joint 'j_revolute' must be a unit vector (its length is 2)");
  expect_edit_error("axes: [[1, 0, 0], [0, 0, 1]]", "axes: [[1, 0, 0], [0, 0, 1.01]]",
                    "tail axis of joint 'j_hardy_spicer' must be a unit vector");
  expect_edit_error("axes: [[1, 0, 0], [0, 0, 1]]", "axes: [[1, 0, 0], [0.0998, 0, 0.995]]", "must be perpendicular");
  expect_edit_error("axes: [[1, 0, 0], [0, 0, 1]]", "axes: [[1, 0, 0]]", "must be a list of two axes");
  expect_edit_error("    range_deg: [[-10, 20], [-30, 40], [-50, 60]]\n",
                    "    axis: [1, 0, 0]\n    range_deg: [[-10, 20], [-30, 40], [-50, 60]]\n", "spherical joint",
                    "    axis: [1, 0, 0]\n    range");
  expect_edit_error("    axis: [1, 0, 0]\n", "    axes: [[1, 0, 0], [1, 0, 0]]\n", "takes one 'axis', not 'axes'");
  expect_edit_error("    axes: [[1, 0, 0], [0, 0, 1]]\n", "    axis: [1, 0, 0]\n", "takes 'axes: [q_head, q_tail]'",
                    "    axis: [1, 0, 0]\n    range_deg: [[-20");
}

TEST(ModelFileErrors, JointsMustReferToExistingSegments) {
  expect_edit_error("    head: b\n", "    head: bb\n",
                    "head of joint 'j_revolute' 'bb' is not a segment of this model");
  expect_edit_error("    tail: a\n", "    tail: nothing\n", "tail of joint 'j_spherical' 'nothing' is not a segment");
  expect_edit_error("{name: tip, segment: c,", "{name: tip, segment: d,", "segment of site 'tip' 'd' is not a segment");
  expect_edit_error("root: base", "root: trunk", "root 'trunk' is not a segment");
  {
    const std::string text = replace(kValid, "    head: b\n    tail: c\n", "    head: b\n    tail: b\n");
    expect_error(text, line_of(text, "    head: b\n    tail: b") + 1, "joins segment 'b' to itself");
  }
}

TEST(ModelFileErrors, DuplicateNamesWithinAKind) {
  expect_error(replace(kValid, "  - name: c\n", "  - name: a\n"), line_of(kValid, "  - name: c\n"),
               "duplicate segment name 'a' (first at line " + std::to_string(line_of(kValid, "  - name: a\n")) + ")");
  expect_edit_error("  - name: j_revolute", "  - name: j_spherical", "duplicate joint name 'j_spherical'",
                    "  - name: j_spherical\n    type: revolute");
  expect_edit_error("{name: a, segment: a}", "{name: tip, segment: a}", "duplicate site name 'tip'");
  expect_edit_error("{name: a, segment: a}", "{name: j_revolute, segment: a}",
                    "site name 'j_revolute' is already the name of a joint");
}

TEST(ModelFileErrors, TreeStructureIsChecked) {
  // b gets a second parent.
  expect_edit_error("    head: b\n    tail: c\n", "    head: base\n    tail: b\n", "segment 'b' has two parents",
                    "  - name: j_revolute");
  // The root as a tail.
  expect_edit_error("    head: b\n    tail: c\n", "    head: b\n    tail: base\n",
                    "makes the root segment 'base' a tail", "  - name: j_revolute");
  // c is not joined to anything.
  {
    std::string text = kValid;
    const auto jr = text.find("  - name: j_revolute");
    text.erase(jr, text.find("sites:") - jr);
    text = replace(text, "segment: c,", "segment: b,");
    expect_error(text, line_of(text, "  - name: c"), "segment 'c' is not connected to the root 'base'");
  }
  // a → b → a with base alone: a cycle (each segment one parent, the root none).
  {
    const std::string text = R"(kcgmm_model: 1
name: loop
segments:
  - {name: base, shape: {type: box, size: [1, 1, 1]}}
  - {name: a, shape: {type: box, size: [1, 1, 1]}}
  - {name: b, shape: {type: box, size: [1, 1, 1]}}
joints:
  - {name: ab, type: spherical, head: a, tail: b, head_anchor: [0, 0, 0], tail_anchor: [0, 0, 0]}
  - {name: ba, type: spherical, head: b, tail: a, head_anchor: [0, 0, 0], tail_anchor: [0, 0, 0]}
)";
    expect_error(text, line_of(text, "{name: ab"), "form a cycle");
  }
}

TEST(ModelFileErrors, RangesAreChecked) {
  expect_edit_error("range_deg: [[0, 110]]", "range_deg: [[110, 0]]", "lower bound 110 exceeds upper bound 0");
  expect_edit_error("range_deg: [[0, 110]]", "range_deg: [[0, 110], [0, 1]]",
                    "must list 1 [lo, hi] pair (one per degree of freedom of a revolute joint)");
  expect_edit_error("range_deg: [[-20, 90], [-25, 25]]", "range_deg: [[-20, 90]]", "must list 2 [lo, hi] pairs");
  expect_edit_error("range_deg: [[0, 110]]", "range_deg: [[0, 200]]", "must lie in [-180, 180]");
  expect_edit_error("range_deg: [[0, 110]]", "range_deg: [[0]]", "must be a list of 2 numbers");
}

TEST(ModelFileErrors, SigmasMustBePositive) {
  expect_edit_error("defaults: {sigma_position: 0.002", "defaults: {sigma_position: 0",
                    "sigma_position must be positive");
  expect_edit_error("    sigma_axis: 0.04", "    sigma_axis: -0.04",
                    "sigma_axis of joint 'j_revolute' must be positive");
  expect_edit_error("    sigma_position: 0.005", "    sigma_position: 0",
                    "sigma_position of joint 'j_hardy_spicer' must be positive");
}

TEST(ModelFileErrors, LoadModelNamesThePath) {
  try {
    load_model("/nonexistent/dir/model.yaml");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/dir/model.yaml");
    EXPECT_NE(e.reason().find("no such model file"), std::string::npos);
  }
  EXPECT_THROW(load_model("models"), InputError);  // a directory
  const std::string path = (std::filesystem::temp_directory_path() / "kcgmm_model_file_test_bad.yaml").string();
  {
    std::ofstream out(path);
    out << replace(kValid, "radius: 0.01", "radius: -1");
  }
  try {
    load_model(path);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.line(), line_of(kValid, "radius: 0.01"));
    EXPECT_NE(std::string(e.what()).find(path + ":" + std::to_string(e.line()) + ": cylinder radius must be positive"),
              std::string::npos)
        << e.what();
  }
  std::filesystem::remove(path);
}

// --- the shipped models -------------------------------------------------------------

TEST(ShippedModels, HandHasTheSixteenSegmentsFifteenJointsTwentySevenDof) {
  const Model m = load_model("models/hand.yaml");
  EXPECT_EQ(m.num_segments(), 16);
  EXPECT_EQ(m.num_joints(), 15);
  EXPECT_EQ(m.degrees_of_freedom(), 27);
  EXPECT_EQ(m.segments[m.root].name, "palm");
  int spherical = 0, hardy_spicer = 0, revolute = 0;
  for (const Joint& j : m.joints) {
    spherical += j.type == JointType::spherical;
    hardy_spicer += j.type == JointType::hardy_spicer;
    revolute += j.type == JointType::revolute;
    EXPECT_EQ(j.range.size(), static_cast<std::size_t>(degrees_of_freedom(j.type))) << j.name;
  }
  EXPECT_EQ(spherical, 1);     // thumb CMC
  EXPECT_EQ(hardy_spicer, 4);  // finger MCPs
  EXPECT_EQ(revolute, 10);     // thumb MCP, IP; finger PIP, DIP
  EXPECT_EQ(m.joints[m.joint_index("thumb_cmc")].type, JointType::spherical);
  for (const char* f : {"index", "middle", "ring", "little"}) {
    EXPECT_EQ(m.joints[m.joint_index(std::string(f) + "_mcp")].type, JointType::hardy_spicer) << f;
    EXPECT_EQ(m.joints[m.joint_index(std::string(f) + "_pip")].type, JointType::revolute) << f;
    EXPECT_EQ(m.joints[m.joint_index(std::string(f) + "_dip")].type, JointType::revolute) << f;
  }
  for (const char* s : {"wrist", "thumb_tip", "index_tip", "middle_tip", "ring_tip", "little_tip"}) {
    bool found = false;
    for (const Site& site : m.sites) found |= site.name == s;
    EXPECT_TRUE(found) << s;
  }
  for (const Segment& s : m.segments) EXPECT_EQ(s.shape.type, ShapeType::cylinder) << s.name;
}

TEST(ShippedModels, BodiesHaveTheNamedJointsAndSites) {
  // body: 15 segments (hands, feet and the pelvis too), 14 joints; body19: the paper's 10 and 9.
  for (const auto& [file, dof] : {std::pair{"models/body.yaml", 40}, std::pair{"models/body19.yaml", 19}}) {
    const Model m = load_model(file);
    const bool extremities = dof == 40;
    EXPECT_EQ(m.num_segments(), extremities ? 15 : 10) << file;
    EXPECT_EQ(m.num_joints(), extremities ? 14 : 9) << file;
    EXPECT_EQ(m.degrees_of_freedom(), dof) << file;
    EXPECT_EQ(m.segments[m.root].name, "torso");
    for (const char* s : {"torso", "head", "left_upper_arm", "right_upper_arm", "left_lower_arm", "right_lower_arm",
                          "left_thigh", "right_thigh", "left_shin", "right_shin"})
      EXPECT_GE(m.segment_index(s), 0) << file << " " << s;
    for (const char* j : {"neck", "left_shoulder", "right_shoulder", "left_elbow", "right_elbow", "left_hip",
                          "right_hip", "left_knee", "right_knee"})
      EXPECT_GE(m.joint_index(j), 0) << file << " " << j;
    std::set<std::string> sites;
    for (const Site& s : m.sites) sites.insert(s.name);
    if (extremities) {  // wrists and ankles are joints
      EXPECT_EQ(sites, (std::set<std::string>{"pelvis", "thorax", "head"})) << file;
      for (const char* j : {"left_wrist", "right_wrist", "left_ankle", "right_ankle"})
        EXPECT_GE(m.joint_index(j), 0) << j;
    } else {
      EXPECT_EQ(sites, (std::set<std::string>{"pelvis", "thorax", "head", "left_wrist", "right_wrist", "left_ankle",
                                              "right_ankle"}))
          << file;
    }
    const JointType limb = extremities ? JointType::spherical : JointType::hardy_spicer;
    EXPECT_EQ(m.joints[m.joint_index("left_shoulder")].type, limb);
    EXPECT_EQ(m.joints[m.joint_index("right_hip")].type, limb);
    EXPECT_EQ(m.joints[m.joint_index("neck")].type, extremities ? JointType::spherical : JointType::revolute);
    EXPECT_EQ(m.joints[m.joint_index("left_knee")].type, JointType::revolute);
    EXPECT_EQ(m.joints[m.joint_index("right_elbow")].type, JointType::revolute);
    if (extremities) {  // the pelvis hangs from the torso at the hips' midpoint (the pelvis site)
      const int l = m.joint_index("lumbar");
      ASSERT_GE(l, 0);
      EXPECT_EQ(m.joints[l].head, m.root);
      EXPECT_EQ(m.segments[m.joints[l].tail].name, "hips");
      const Site& pelvis =
          *std::find_if(m.sites.begin(), m.sites.end(), [](const Site& s) { return s.name == "pelvis"; });
      EXPECT_LT((m.joints[l].a_head - pelvis.offset).norm(), 1e-9);
    }
  }
}

TEST(ShippedModels, RestPosesSatisfyEveryConstraintExactly) {
  for (const char* file : {"models/hand.yaml", "models/body.yaml", "models/body19.yaml"}) {
    const Model m = load_model(file);
    EXPECT_LT(constraint_residual(m, rest_pose(m)), 1e-12) << file;
    const Pose fk = forward_kinematics(m, zero_angles(m));
    EXPECT_LT(constraint_residual(m, fk), 1e-12) << file;
    for (int i = 0; i < m.num_segments(); ++i)
      EXPECT_LT((fk.components[i].mu - m.rest_centers[i]).norm(), 1e-12) << file;
  }
}

TEST(ShippedModels, HandFlexionCurlsTowardThePalm) {
  const Model m = load_model("models/hand.yaml");
  const Pose rest = rest_pose(m);
  // Palmar side is +z; fingers point along +y, the thumb along +x.
  for (const char* f : {"index", "middle", "ring", "little"}) {
    const std::string tip = std::string(f) + "_tip";
    EXPECT_GT(point(m, rest, tip).y(), point(m, rest, std::string(f) + "_mcp").y() + 0.04) << f;
    for (const char* j : {"_mcp", "_pip", "_dip"}) {
      const Pose bent = bend(m, std::string(f) + j, 0, 30);
      EXPECT_GT(point(m, bent, tip).z() - point(m, rest, tip).z(), 0.002) << f << j;
    }
  }
  // Thumb: flexion at MCP and IP brings the tip toward the fingers (+y) and the palm (+z).
  EXPECT_GT(point(m, rest, "thumb_tip").x(), point(m, rest, "thumb_cmc").x() + 0.06);
  for (const char* j : {"thumb_mcp", "thumb_ip"}) {
    const Vec3 d = point(m, bend(m, j, 0, 30), "thumb_tip") - point(m, rest, "thumb_tip");
    EXPECT_GT(d.y(), 0.002) << j;
    EXPECT_GT(d.z(), 0.001) << j;
  }
  // The index lies on the thumb's side (+x) of the little finger.
  EXPECT_GT(point(m, rest, "index_mcp").x(), point(m, rest, "little_mcp").x() + 0.05);
}

TEST(ShippedModels, HandDimensionsAreThoseOfAnAdultHand) {
  const Model m = load_model("models/hand.yaml");
  const Pose rest = rest_pose(m);
  const double length = (point(m, rest, "middle_tip") - point(m, rest, "wrist")).norm();
  EXPECT_GT(length, 0.16);  // adult hand length, wrist to middle fingertip: about 0.17-0.20 m
  EXPECT_LT(length, 0.21);
  const double breadth = (point(m, rest, "index_mcp") - point(m, rest, "little_mcp")).norm();
  EXPECT_GT(breadth, 0.05);
  EXPECT_LT(breadth, 0.08);
}

TEST(ShippedModels, BodyStandsWithLimbsHangingAndMirrorSymmetric) {
  for (const char* file : {"models/body.yaml", "models/body19.yaml"}) {
    const Model m = load_model(file);
    const Pose p = rest_pose(m);
    const double top = point(m, p, "head").z();
    EXPECT_GT(top, 1.6) << file;
    EXPECT_LT(top, 1.8) << file;
    EXPECT_GT(point(m, p, "left_ankle").z(), 0.0);
    EXPECT_LT(point(m, p, "left_ankle").z(), 0.12);
    for (const char* side : {"left_", "right_"}) {
      const std::string s(side);
      // Arms and legs hang straight down: shoulder, elbow and wrist share x and y.
      for (const auto& chain : {std::vector<std::string>{s + "shoulder", s + "elbow", s + "wrist"},
                                std::vector<std::string>{s + "hip", s + "knee", s + "ankle"}}) {
        for (std::size_t k = 1; k < chain.size(); ++k) {
          const Vec3 d = point(m, p, chain[k - 1]) - point(m, p, chain[k]);
          EXPECT_LT(d.head<2>().norm(), 1e-12) << file << " " << chain[k];
          EXPECT_GT(d.z(), 0.15) << file << " " << chain[k];
        }
      }
    }
    // Left is +x, right is −x, mirror images of each other.
    for (const char* n : {"shoulder", "elbow", "wrist", "hip", "knee", "ankle"}) {
      const Vec3 l = point(m, p, std::string("left_") + n), r = point(m, p, std::string("right_") + n);
      EXPECT_GT(l.x(), 0.05) << n;
      EXPECT_LT((l - Vec3(-r.x(), r.y(), r.z())).norm(), 1e-12) << n;
    }
    EXPECT_NEAR(point(m, p, "pelvis").x(), 0.0, 1e-12);
    EXPECT_LT((point(m, p, "pelvis") - 0.5 * (point(m, p, "left_hip") + point(m, p, "right_hip"))).norm(), 1e-12);
    EXPECT_LT((point(m, p, "thorax") - point(m, p, "neck")).norm(), 1e-12);
  }
}

TEST(ShippedModels, PositiveFlexionOfElbowsAndKneesBendsTheRightWay) {
  for (const char* file : {"models/body.yaml", "models/body19.yaml"}) {
    const Model m = load_model(file);
    const Pose rest = rest_pose(m);
    for (const char* side : {"left_", "right_"}) {
      const std::string s(side);
      // The body faces −y: the forearm comes forward, the shin goes back.
      EXPECT_LT(point(m, bend(m, s + "elbow", 0, 90), s + "wrist").y() - point(m, rest, s + "wrist").y(), -0.15)
          << file;
      EXPECT_GT(point(m, bend(m, s + "knee", 0, 90), s + "ankle").y() - point(m, rest, s + "ankle").y(), 0.3) << file;
    }
  }
  // body19: Hardy-Spicer flexion swings arms and legs forward, abduction outward.
  const Model m = load_model("models/body19.yaml");
  const Pose rest = rest_pose(m);
  for (const auto& [side, out] : {std::pair{"left_", 1.0}, std::pair{"right_", -1.0}}) {
    const std::string s(side);
    EXPECT_LT(point(m, bend(m, s + "shoulder", 0, 45), s + "wrist").y() - point(m, rest, s + "wrist").y(), -0.1);
    EXPECT_LT(point(m, bend(m, s + "hip", 0, 45), s + "ankle").y() - point(m, rest, s + "ankle").y(), -0.2);
    EXPECT_GT(out * (point(m, bend(m, s + "shoulder", 1, 45), s + "wrist").x() - point(m, rest, s + "wrist").x()), 0.1);
    EXPECT_GT(out * (point(m, bend(m, s + "hip", 1, 30), s + "ankle").x() - point(m, rest, s + "ankle").x()), 0.1);
  }
}

// --- finding built-in models --------------------------------------------------------

TEST(BuiltinModels, ResolveFindsTheSourceTreeModels) {
  unsetenv("KCGMM_MODEL_DIR");
  const auto names = builtin_model_names();
  for (const char* n : {"hand", "body", "body19"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  const std::string path = builtin_model_path("hand");
  ASSERT_FALSE(path.empty());
  EXPECT_TRUE(std::filesystem::equivalent(path, std::string(KCGMM_SOURCE_DIR) + "/models/hand.yaml"));
  EXPECT_EQ(resolve_model("hand").num_segments(), 16);
  EXPECT_EQ(resolve_model("body").degrees_of_freedom(), 40);
  EXPECT_EQ(resolve_model("models/body19.yaml").degrees_of_freedom(), 19);  // a path
}

TEST(BuiltinModels, ModelDirEnvironmentVariableComesFirst) {
  const auto dir = std::filesystem::temp_directory_path() / "kcgmm_model_dir_test";
  std::filesystem::create_directories(dir);
  {
    std::ofstream out(dir / "hand.yaml");
    out << kValid;
  }
  setenv("KCGMM_MODEL_DIR", dir.c_str(), 1);
  EXPECT_EQ(resolve_model("hand").name, "chain");
  EXPECT_TRUE(std::filesystem::equivalent(builtin_model_path("hand"), dir / "hand.yaml"));
  EXPECT_EQ(resolve_model("body").name, "body");  // not in the folder: falls through to the source tree
  unsetenv("KCGMM_MODEL_DIR");
  std::filesystem::remove_all(dir);
}

TEST(BuiltinModels, UnknownNamesAndPathTricksAreRejected) {
  EXPECT_TRUE(builtin_model_path("no_such_model").empty());
  EXPECT_TRUE(builtin_model_path("../models/hand").empty());
  EXPECT_TRUE(builtin_model_path("").empty());
  try {
    resolve_model("no_such_model");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "no_such_model");
    EXPECT_NE(e.reason().find("hand"), std::string::npos) << e.what();  // lists the built-in names
  }
  EXPECT_THROW(resolve_model("no/such/file.yaml"), InputError);
}
