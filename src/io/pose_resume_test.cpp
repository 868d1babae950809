// Torn poses files (issue 12): a partial last line after a disk-full or a
// kill is left out by every reader with a warning, cut by cut_torn_tail
// before --resume appends; PoseWriter's create mode never truncates a file.
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/poses.hpp>

#include <gtest/gtest.h>

#include "io/test_scratch.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

namespace kcgmm {
namespace {

const test::ScratchDir& scratch() {
  static const test::ScratchDir dir("kcgmm_pose_resume_test");
  return dir;
}

using test::slurp;

std::string line(long frame) {
  PoseRecord r;
  r.frame = frame;
  r.model = "hand";
  r.joints["wrist"] = Vec3(0.1 * double(frame), 0.2, 0.3);
  return to_json_line(r) + "\n";
}

TEST(TornPoses, ReadersLeaveOutAPartialLastLine) {
  const std::string whole = line(0) + line(1);
  const std::string torn = line(2).substr(0, 25);  // no newline, not JSON
  const std::string path = scratch().write("torn.jsonl", whole + torn);
  const auto records = read_poses(path);
  ASSERT_EQ(records.size(), 2u);
  EXPECT_EQ(records[1].frame, 1);
  // A bad line that is not the last one, or ends with a newline, is an error.
  EXPECT_THROW(read_poses(scratch().write("bad_middle.jsonl", line(0) + torn + "\n" + line(1))), InputError);
  EXPECT_THROW(read_poses(scratch().write("bad_last.jsonl", line(0) + torn + "\n")), InputError);
}

TEST(TornPoses, CutTornTailTruncatesTheFileToItsLastCompleteRecord) {
  const std::string whole = line(0) + line(1);
  const std::string path = scratch().write("cut.jsonl", whole + line(2).substr(0, 40));
  const auto records = cut_torn_tail(path);
  EXPECT_EQ(records.size(), 2u);
  EXPECT_EQ(slurp(path), whole);
  // A complete last record that lost only its newline gets it back.
  std::string last = line(2);
  last.pop_back();
  const std::string lost = scratch().write("lost_newline.jsonl", whole + last);
  EXPECT_EQ(cut_torn_tail(lost).size(), 3u);
  EXPECT_EQ(slurp(lost), whole + line(2));
  // Appending after the cut gives a well-formed file.
  {
    PoseWriter writer(path, PoseWriter::Mode::append);
    PoseRecord r;
    r.frame = 2;
    r.model = "hand";
    r.joints["wrist"] = Vec3(0.2, 0.2, 0.3);
    writer.write(r);
  }
  EXPECT_EQ(read_poses(path).size(), 3u);
}

TEST(TornPoses, CreateModeRefusesAnExistingFile) {
  const std::string path = scratch().write("done.jsonl", line(0));
  try {
    PoseWriter writer(path, PoseWriter::Mode::create);
    ADD_FAILURE() << "an existing poses file was opened for writing";
  } catch (const InputError& e) {
    EXPECT_NE(e.reason().find("--force"), std::string::npos) << e.what();
  }
  EXPECT_EQ(slurp(path), line(0));
  const std::string fresh = scratch().file("fresh.jsonl");
  PoseWriter writer(fresh, PoseWriter::Mode::create);
  EXPECT_TRUE(std::filesystem::exists(fresh));
}

}  // namespace
}  // namespace kcgmm
