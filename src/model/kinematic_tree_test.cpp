#include "model/testing.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/core/model_file.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

using namespace kcgmm;

namespace {

// The tree derived the long way, from the joints alone (what every user of the
// tree did before it was stored): each segment's parent joint by scanning for
// its tail, its children by scanning for its head.
void expect_tree_of_joints(const Model& m) {
  const KinematicTree& t = m.tree();
  const int K = m.num_segments();
  ASSERT_EQ(int(t.parent_joint.size()), K);
  ASSERT_EQ(int(t.parent.size()), K);
  ASSERT_EQ(int(t.child_joints.size()), K);
  EXPECT_TRUE(t.forest);
  for (int s = 0; s < K; ++s) {
    int parent_joint = -1;
    std::vector<int> children;
    for (int j = 0; j < m.num_joints(); ++j) {
      if (m.joints[j].tail == s) parent_joint = j;
      if (m.joints[j].head == s) children.push_back(j);
    }
    EXPECT_EQ(t.parent_joint[s], parent_joint) << m.segments[s].name;
    EXPECT_EQ(t.parent[s], parent_joint >= 0 ? m.joints[parent_joint].head : -1) << m.segments[s].name;
    EXPECT_EQ(t.child_joints[s], children) << m.segments[s].name;
  }
  // segment_order: every segment once, each after its parent; joint_order:
  // every joint once, its head placed (the root, or an earlier joint's tail).
  ASSERT_EQ(int(t.segment_order.size()), K);
  std::vector<int> position(K, -1);
  for (int k = 0; k < K; ++k) position[t.segment_order[k]] = k;
  for (int s = 0; s < K; ++s) {
    ASSERT_GE(position[s], 0);
    if (t.parent[s] >= 0) {
      EXPECT_LT(position[t.parent[s]], position[s]);
    }
  }
  ASSERT_EQ(int(t.joint_order.size()), m.num_joints());
  std::vector<bool> placed(K, false), used(m.num_joints(), false);
  for (int s = 0; s < K; ++s) placed[s] = t.parent_joint[s] < 0;
  for (int j : t.joint_order) {
    EXPECT_FALSE(used[j]);
    used[j] = true;
    EXPECT_TRUE(placed[m.joints[j].head]) << m.joints[j].name;
    placed[m.joints[j].tail] = true;
  }
  EXPECT_EQ(m.topological_joint_order(), t.joint_order);
}

}  // namespace

TEST(KinematicTree, StoredTreeOfEveryShippedModelEqualsTheOneDerivedFromItsJoints) {
  for (const char* name : {"arm", "body", "body19", "hand"}) {
    SCOPED_TRACE(name);
    expect_tree_of_joints(load_model(std::string("models/") + name + ".yaml"));
  }
  expect_tree_of_joints(test_models::chain_model());
}

TEST(KinematicTree, ChildrenAreBreadthFirstInTheJointsOrder) {
  // root 0 with children 2 then 1 (joint order), 1 with child 3.
  Model m = test_models::chain_model();
  m.joints[0].head = 0, m.joints[0].tail = 2;
  m.joints[1].head = 0, m.joints[1].tail = 1;
  m.joints[2].head = 1, m.joints[2].tail = 3;
  m.compute_tree();
  const KinematicTree& t = m.tree();
  EXPECT_EQ(t.segment_order, (std::vector<int>{0, 2, 1, 3}));
  EXPECT_EQ(t.joint_order, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(t.child_joints[0], (std::vector<int>{0, 1}));
}

TEST(KinematicTree, AStaleTreeIsRefusedUntilRecomputed) {
  Model m = test_models::chain_model();
  m.joints[2].head = 0;  // c now hangs from base
  EXPECT_THROW(m.tree(), OptionError);
  EXPECT_THROW(m.validate(), OptionError);
  m.compute_tree();
  EXPECT_EQ(m.tree().parent[3], 0);
  m.segments.push_back(m.segments[0]);  // a segment more
  EXPECT_THROW(m.tree(), OptionError);
  EXPECT_THROW(Model().tree(), OptionError);  // never computed
}

TEST(KinematicTree, JointsWithoutATreeAreNoForest) {
  Model blobs;  // no joints: every segment a root
  blobs.segments.resize(3);
  blobs.compute_tree();
  EXPECT_TRUE(blobs.tree().forest);
  EXPECT_EQ(blobs.tree().segment_order, (std::vector<int>{0, 1, 2}));
  EXPECT_TRUE(blobs.tree().joint_order.empty());

  Model two_parents = test_models::chain_model();
  two_parents.joints[2].tail = 2;  // b is the tail of j1 and of j2
  two_parents.compute_tree();
  EXPECT_FALSE(two_parents.tree().forest);
  EXPECT_EQ(two_parents.tree().parent_joint[2], 1);  // the first joint into b

  Model cycle = test_models::chain_model();
  cycle.joints[0].head = 3;  // base → a → b → c → a: a has one parent, but no root reaches it
  cycle.joints[0].tail = 1;
  cycle.compute_tree();
  EXPECT_FALSE(cycle.tree().forest);
  EXPECT_EQ(cycle.tree().segment_order, (std::vector<int>{0}));

  Model missing = test_models::chain_model();
  missing.joints[1].tail = 9;
  missing.compute_tree();
  EXPECT_FALSE(missing.tree().forest);
}
