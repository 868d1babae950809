// The one file writer (issue 12): atomic replace for regular files only;
// devices, pipes and symlink targets are written in place, never replaced.
#include "io/file_util.hpp"

#include <kcgmm/core/error.hpp>

#include <gtest/gtest.h>

#include "io/test_scratch.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

namespace kcgmm {
namespace {

namespace fs = std::filesystem;

const test::ScratchDir& scratch() {
  static const test::ScratchDir dir("kcgmm_file_util_test");
  return dir;
}

using test::slurp;

TEST(WriteAtomically, RegularFileIsReplacedAndAFailedFillLeavesTheOldOne) {
  const std::string path = scratch().write("regular.txt", "old");
  io::write_atomically(path, std::string_view("new"));
  EXPECT_EQ(slurp(path), "new");
  EXPECT_THROW(io::write_atomically(path,
                                    [](std::ostream& out) {
                                      out << "half";
                                      throw InputError("x", "fill failed");
                                    }),
               InputError);
  EXPECT_EQ(slurp(path), "new");
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

TEST(WriteAtomically, SymlinkStaysALinkAndItsTargetIsWritten) {
  const std::string target = scratch().write("target.txt", "old");
  const std::string link = scratch().file("link.txt");
  fs::create_symlink(target, link);
  io::write_atomically(link, std::string_view("through the link"));
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(link)));
  EXPECT_EQ(slurp(target), "through the link");
}

TEST(WriteAtomically, DevicesAreWrittenInPlaceAndAFullDeviceIsAnError) {
  io::write_atomically("/dev/null", std::string_view("nothing"));
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
  EXPECT_FALSE(fs::exists("/dev/null.tmp"));
  if (fs::exists("/dev/full")) {
    try {
      io::write_atomically("/dev/full", std::string(1 << 16, 'x'));
      ADD_FAILURE() << "a write to /dev/full succeeded";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "/dev/full");
    }
    EXPECT_TRUE(fs::is_character_file("/dev/full"));
  }
}

TEST(WriteAtomically, NamedPipeIsWrittenNotReplaced) {
  const std::string fifo = scratch().file("pipe");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::string got;
  std::thread reader([&] { got = slurp(fifo); });
  io::write_atomically(fifo, std::string_view("through the pipe"));
  reader.join();
  EXPECT_EQ(got, "through the pipe");
  EXPECT_TRUE(fs::is_fifo(fifo));
}

TEST(Quoted, LongTokensAreCut) {
  EXPECT_EQ(io::quoted("abc"), "'abc'");
  const std::string q = io::quoted(std::string(10000000, 'z'));
  EXPECT_LT(q.size(), 80u);
  EXPECT_NE(q.find("10000000 bytes"), std::string::npos) << q;
}

}  // namespace
}  // namespace kcgmm
