// The manifest is checked in full before anything runs: every bad row is an
// InputError naming the manifest file and line.
#include "io/test_scratch.hpp"

#include <kcgmm/batch/batch.hpp>
#include <kcgmm/core/error.hpp>

#include <gtest/gtest.h>

namespace kcgmm {
namespace {

class ManifestTest : public ::testing::Test {
 protected:
  test::ScratchDir dir{"kcgmm_manifest_test"};
  void SetUp() override {
    dir.write("seq/frames/000000.xyz", "0 0 0\n0.01 0 0\n");
    dir.write("seq/init.json", "{}\n");
  }
  // The message of the InputError that reading `csv` throws (empty: none).
  std::string error_of(const std::string& csv) {
    const std::string path = dir.write("m.csv", csv);
    try {
      read_manifest(path);
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), path);
      return e.what();
    }
    return "";
  }
};

TEST_F(ManifestTest, reads_rows_options_and_paths_relative_to_the_manifest) {
  const std::string path = dir.write("m.csv",
                                     "# a comment\n"
                                     "name,model,frames,init,max-iterations,tolerance,no_calibrate,init-as-given,grow\n"
                                     "a,hand,seq/frames,seq/init.json,7,1e-5,true,true,2\n"
                                     "\n"
                                     "\"b\", body ,seq/frames,seq/init.json,,,,,\n");
  const Manifest m = read_manifest(path);
  ASSERT_EQ(m.sequences.size(), 2u);
  EXPECT_EQ(m.sequences[0].name, "a");
  EXPECT_EQ(m.sequences[0].line, 3);
  EXPECT_EQ(m.sequences[0].frames, (dir.path() / "seq/frames").string());
  EXPECT_EQ(m.sequences[0].init, (dir.path() / "seq/init.json").string());
  EXPECT_EQ(m.sequences[0].track.em.max_iterations, 7);
  EXPECT_DOUBLE_EQ(m.sequences[0].track.em.tolerance, 1e-5);
  EXPECT_FALSE(m.sequences[0].calibrate);
  EXPECT_FALSE(m.sequences[0].check_init_sides);
  EXPECT_EQ(m.sequences[0].carve.grow_px, 2);
  EXPECT_EQ(m.sequences[1].carve.grow_px, 0);
  EXPECT_EQ(m.sequences[1].name, "b");
  EXPECT_EQ(m.sequences[1].line, 5);
  EXPECT_EQ(m.sequences[1].model, "body");
  EXPECT_EQ(m.sequences[1].track.em.max_iterations, EmOptions{}.max_iterations);  // empty cell: default
  EXPECT_TRUE(m.sequences[1].calibrate);
  EXPECT_TRUE(m.sequences[1].check_init_sides);
  EXPECT_NE(m.sequences[0].fingerprint, m.sequences[1].fingerprint);
}

// The EM and tracking options of `kcgmm track` beyond the paper, as columns.
TEST_F(ManifestTest, reads_the_tracking_options_of_track) {
  const std::string path =
      dir.write("m.csv",
                "name,model,frames,init,parameter-tolerance,acceleration,motion-prediction,"
                "lost-min-explained,lost-max-limit,lost-min-support,outlier-weight,full-fit-when-lost\n"
                "a,hand,seq/frames,seq/init.json,0.5,squarem,1,0.6,0.1,0.2,0,no\n"
                "b,hand,seq/frames,seq/init.json,,,,,,,,\n");
  const Manifest m = read_manifest(path);
  ASSERT_EQ(m.sequences.size(), 2u);
  const TrackOptions& a = m.sequences[0].track;
  EXPECT_DOUBLE_EQ(a.em.parameter_tolerance, 0.5);
  EXPECT_EQ(a.em.acceleration, Acceleration::squarem);
  EXPECT_DOUBLE_EQ(a.motion_prediction, 1.0);
  EXPECT_DOUBLE_EQ(a.lost_rule.min_explained, 0.6);
  EXPECT_DOUBLE_EQ(a.lost_rule.max_limit_displacement, 0.1);
  EXPECT_DOUBLE_EQ(a.lost_rule.min_support, 0.2);
  EXPECT_FALSE(a.full_fit_when_lost);
  EXPECT_TRUE(m.sequences[1].track.full_fit_when_lost);
  // Given (0 included), kept as written; empty, the width calibration's default applies.
  EXPECT_DOUBLE_EQ(a.em.outlier_weight, 0.0);
  EXPECT_TRUE(m.sequences[0].given_em.outlier_weight);
  EXPECT_TRUE(m.sequences[0].given_em.parameter_tolerance);
  EXPECT_FALSE(m.sequences[1].given_em.outlier_weight);
  EXPECT_FALSE(m.sequences[1].given_em.parameter_tolerance);
  const TrackOptions& b = m.sequences[1].track;  // empty cells: TrackOptions' defaults
  EXPECT_EQ(b.em.acceleration, TrackOptions{}.em.acceleration);
  EXPECT_DOUBLE_EQ(b.motion_prediction, TrackOptions{}.motion_prediction);
  EXPECT_DOUBLE_EQ(b.lost_rule.min_explained, TrackOptions{}.lost_rule.min_explained);
  EXPECT_NE(m.sequences[0].fingerprint, m.sequences[1].fingerprint);
  EXPECT_NE(error_of("name,model,frames,init,acceleration\na,hand,seq/frames,seq/init.json,fast\n").find("m.csv:2:"),
            std::string::npos);
}

TEST_F(ManifestTest, missing_column_is_named_on_the_header_line) {
  const std::string e = error_of("name,frames,init\na,seq/frames,seq/init.json\n");
  EXPECT_NE(e.find("m.csv:1: missing column 'model'"), std::string::npos) << e;
  const std::string f = error_of("name,model,init\na,hand,seq/init.json\n");
  EXPECT_NE(f.find("m.csv:1: missing column 'frames'"), std::string::npos) << f;
}

TEST_F(ManifestTest, unknown_column_is_named) {
  const std::string e = error_of("name,model,frames,init,tolerence\na,hand,seq/frames,seq/init.json,1e-5\n");
  EXPECT_NE(e.find("m.csv:1: unknown column 'tolerence'"), std::string::npos) << e;
}

TEST_F(ManifestTest, duplicate_name_names_both_lines) {
  const std::string e = error_of(
      "name,model,frames,init\na,hand,seq/frames,seq/init.json\nb,hand,seq/frames,seq/init.json\n"
      "a,hand,seq/frames,seq/init.json\n");
  EXPECT_NE(e.find("m.csv:4: duplicate name 'a' (first on line 2)"), std::string::npos) << e;
}

TEST_F(ManifestTest, path_that_does_not_exist_is_named_with_its_line) {
  const std::string e =
      error_of("name,model,frames,init\na,hand,seq/frames,seq/init.json\nb,hand,seq/frames,seq/nope.json\n");
  EXPECT_NE(e.find("m.csv:3: init '"), std::string::npos) << e;
  EXPECT_NE(e.find("seq/nope.json' does not exist"), std::string::npos) << e;
  const std::string f = error_of("name,model,frames,init\na,hand,seq/empty,seq/init.json\n");
  EXPECT_NE(f.find("m.csv:2: frames: "), std::string::npos) << f;
}

TEST_F(ManifestTest, unknown_model_is_named_with_its_line) {
  const std::string e =
      error_of("name,model,frames,init\na,hand,seq/frames,seq/init.json\nb,octopus,seq/frames,seq/init.json\n");
  EXPECT_NE(e.find("m.csv:3: unknown model 'octopus'"), std::string::npos) << e;
}

TEST_F(ManifestTest, bad_rows_are_named) {
  EXPECT_NE(error_of("name,model,frames,init\na,hand,seq/frames,seq/init.json,extra\n")
                .find("m.csv:2: 5 fields where the header has 4"),
            std::string::npos);
  EXPECT_NE(error_of("name,model,frames,init,tolerance\na,hand,seq/frames,seq/init.json,abc\n")
                .find("m.csv:2: column 'tolerance': 'abc' is not a number"),
            std::string::npos);
  EXPECT_NE(error_of("name,model,frames,init\n../a,hand,seq/frames,seq/init.json\n")
                .find("m.csv:2: name '../a' is not a folder name"),
            std::string::npos);
  EXPECT_NE(error_of("name,model,frames,cameras,init\na,hand,seq/frames,seq/init.json,seq/init.json\n")
                .find("m.csv:2: both frames and cameras given"),
            std::string::npos);
  // No init: found from the voxels, which a hand model cannot be.
  EXPECT_NE(
      error_of("name,model,frames,init\na,hand,seq/frames,\n").find("m.csv:2: no init, and model 'hand' cannot be"),
      std::string::npos)
      << error_of("name,model,frames,init\na,hand,seq/frames,\n");
  EXPECT_NE(error_of("name,model,frames,init\n\"a,hand,seq/frames,seq/init.json\n")
                .find("m.csv:2: unterminated quoted field"),
            std::string::npos);
}

TEST_F(ManifestTest, init_may_be_left_out_for_a_body) {
  const std::string path = dir.write("m.csv", "name,model,frames,init\na,body,seq/frames,\nb,body,seq/frames,auto\n");
  const Manifest m = read_manifest(path);
  ASSERT_EQ(m.sequences.size(), 2u);
  EXPECT_EQ(m.sequences[0].init, "");
  EXPECT_EQ(m.sequences[1].init, "");  // "auto" is no path
  const std::string no_column = dir.write("n.csv", "name,model,frames\na,body,seq/frames\n");
  EXPECT_EQ(read_manifest(no_column).sequences.at(0).init, "");
}

// Column subject-height, as track --subject-height: for a body found without
// an init, within a body's heights.
TEST_F(ManifestTest, subject_height_sizes_a_body_found_without_an_init) {
  const Manifest m = read_manifest(dir.write("m.csv", "name,model,frames,subject-height\na,body,seq/frames,1.72\n"));
  EXPECT_EQ(m.sequences.at(0).subject_height, 1.72);
  EXPECT_NE(error_of("name,model,frames,init,subject-height\na,body,seq/frames,seq/init.json,1.72\n")
                .find("m.csv:2: subject-height sizes the body found without an init"),
            std::string::npos);
  EXPECT_NE(error_of("name,model,frames,subject-height\na,body,seq/frames,3\n")
                .find("m.csv:2: column 'subject-height': subject_height must be 0 (unknown) or a body's height"),
            std::string::npos);
  EXPECT_NE(error_of("name,model,frames,subject-height,no-calibrate\na,body,seq/frames,1.7,true\n")
                .find("m.csv:2: subject-height and no-calibrate exclude each other"),
            std::string::npos);
}

TEST_F(ManifestTest, convention_sides_are_pooled_or_own) {
  EXPECT_TRUE(BatchSequence{}.pool_convention_sides);
  const Manifest m =
      read_manifest(dir.write("m.csv",
                              "name,model,frames,init,convention-sides\na,body,seq/frames,seq/init.json,own\n"
                              "b,body,seq/frames,seq/init.json,pooled\n"));
  EXPECT_FALSE(m.sequences.at(0).pool_convention_sides);
  EXPECT_TRUE(m.sequences.at(1).pool_convention_sides);
  EXPECT_NE(error_of("name,model,frames,init,convention-sides\na,body,seq/frames,seq/init.json,mirrored\n")
                .find("m.csv:2: column 'convention-sides': expected pooled or own, got 'mirrored'"),
            std::string::npos);
}

TEST_F(ManifestTest, convention_frames_need_an_init_and_its_convention) {
  const Manifest m = read_manifest(
      dir.write("m.csv", "name,model,frames,init,convention-frames\na,body,seq/frames,seq/init.json,10\n"));
  EXPECT_EQ(m.sequences.at(0).convention_frames, 10u);
  EXPECT_NE(error_of("name,model,frames,convention-frames\na,body,seq/frames,10\n")
                .find("m.csv:2: convention-frames needs an init of joints"),
            std::string::npos);
  EXPECT_NE(error_of("name,model,frames,init,convention-frames,joint-convention\na,body,seq/frames,seq/init.json,10,"
                     "model\n")
                .find("m.csv:2: convention-frames: measured on frames fitted from the init, so not with "
                      "joint-convention model"),
            std::string::npos);
  EXPECT_NE(error_of("name,model,frames,init,convention-frames\na,body,seq/frames,seq/init.json,0\n")
                .find("m.csv:2: column 'convention-frames'"),
            std::string::npos);
}

TEST(BatchOptions, shard_must_be_below_the_count) {
  BatchOptions o;
  EXPECT_EQ(o.validate(), "");
  o.shard_index = 3;
  o.shard_count = 3;
  EXPECT_NE(o.validate().find("0..2"), std::string::npos);
}

TEST(BatchOptions, overlap_must_be_below_the_chunk) {
  BatchOptions o;
  o.chunk = 60;
  o.overlap = 60;
  EXPECT_NE(o.validate().find("overlap"), std::string::npos) << o.validate();
  o.overlap = 10;
  EXPECT_EQ(o.validate(), "");
}

}  // namespace
}  // namespace kcgmm
