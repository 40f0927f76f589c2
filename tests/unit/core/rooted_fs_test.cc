// core/rooted_fs.h: what is reached under a root without following links,
// what is never opened (FIFOs, sockets, devices), and what a removal leaves
// outside the root.
#include "core/rooted_fs.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/un.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "core/sha256.h"
#include "tests/support/temp_dir.h"

namespace kickoff::rooted {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

class RootedFsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(root_ + "/b1/t2/a");
    std::ofstream(root_ + "/b1/t2/a/log", std::ios::binary) << "0123456789";
    fs::create_directories(outside_);
    std::ofstream(outside_ + "/secret", std::ios::binary) << "the secret";
    Result<Fd> fd = OpenRoot(root_, "the root");
    ASSERT_TRUE(fd.ok()) << fd.status().ToString();
    fd_ = *std::move(fd);
  }
  // The refusal of opening rel, which must be a FailedPrecondition (or code).
  std::string Refusal(const std::string& rel, StatusCode code = StatusCode::kFailedPrecondition) {
    Result<Opened> f = OpenFile(fd_, rel, std::nullopt);
    EXPECT_FALSE(f.ok()) << rel << " was opened";
    EXPECT_EQ(f.status().code(), code) << f.status().ToString();
    EXPECT_THAT(f.status().message(), ::testing::Not(HasSubstr(dir_.path())));
    Result<Found> c = CheckFile(fd_, rel, std::nullopt);
    EXPECT_FALSE(c.ok());
    return f.status().message();
  }

  kickoff::testing::TempDir dir_;
  std::string root_ = dir_.File("root");
  std::string outside_ = dir_.File("outside");
  Fd fd_;
};

TEST_F(RootedFsTest, ARegularFileOfTheRecordedSizeIsOpenedAndHashed) {
  Result<Opened> f = OpenFile(fd_, "b1/t2/a/log", 10);
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  EXPECT_EQ(f->size, 10);
  Result<Digest> d = HashFile(f->fd, nullptr, 0);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->sha256, Sha256Hex("0123456789"));
  EXPECT_EQ(d->size, 10);
  EXPECT_THAT(OpenFile(fd_, "b1/t2/a/log", 11).status().message(),
              HasSubstr("10 bytes instead of the recorded 11"));
  EXPECT_EQ(CheckFile(fd_, "b1/t2/a/log", 10)->size, 10);
}

TEST_F(RootedFsTest, ALinkInPlaceOfTheFileOrOfAnyDirectoryOnTheWayIsRefused) {
  fs::rename(root_ + "/b1/t2/a/log", root_ + "/b1/t2/a/real");
  fs::create_symlink(outside_ + "/secret", root_ + "/b1/t2/a/log");
  EXPECT_THAT(Refusal("b1/t2/a/log"), HasSubstr("b1/t2/a/log: a symbolic link"));
  fs::remove(root_ + "/b1/t2/a/log");
  fs::rename(root_ + "/b1/t2/a/real", root_ + "/b1/t2/a/log");
  std::ofstream(outside_ + "/log") << "0123456789";
  for (const std::string dir : {"b1/t2/a", "b1/t2", "b1"}) {
    fs::rename(root_ + "/" + dir, root_ + "/" + dir + ".real");
    fs::create_directory_symlink(outside_, root_ + "/" + dir);
    EXPECT_THAT(Refusal("b1/t2/a/log"), HasSubstr(dir + ": a symbolic link")) << dir;
    fs::remove(root_ + "/" + dir);
    fs::rename(root_ + "/" + dir + ".real", root_ + "/" + dir);
  }
  EXPECT_TRUE(OpenFile(fd_, "b1/t2/a/log", 10).ok());
}

TEST_F(RootedFsTest, AHardLinkAFifoASocketADeviceOrADirectoryIsRefusedWithoutBeingOpened) {
  const std::string at = root_ + "/b1/t2/a/";
  fs::create_hard_link(at + "log", outside_ + "/other-name");
  EXPECT_THAT(Refusal("b1/t2/a/log"), HasSubstr("a file with 2 links (a hard link)"));
  fs::remove(outside_ + "/other-name");
  // A FIFO with no writer: opening it for reading without O_NONBLOCK would
  // wait for one for ever; this returns at once.
  ASSERT_EQ(::mkfifo((at + "fifo").c_str(), 0600), 0);
  EXPECT_THAT(Refusal("b1/t2/a/fifo"), HasSubstr("a FIFO"));
  const int s = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  const std::string sock = at + "sock";
  ASSERT_LT(sock.size(), sizeof addr.sun_path);
  std::copy(sock.begin(), sock.end(), addr.sun_path);
  ASSERT_EQ(::bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  EXPECT_THAT(Refusal("b1/t2/a/sock"), HasSubstr("a socket"));
  ::close(s);
  if (::mknod((at + "null").c_str(), S_IFCHR | 0600, makedev(1, 3)) == 0) {
    EXPECT_THAT(Refusal("b1/t2/a/null"), HasSubstr("a device node"));
  }  // else: not root here; the FIFO and the socket stand for it
  EXPECT_THAT(Refusal("b1/t2"), HasSubstr("a directory"));
  EXPECT_THAT(Refusal("b1/t2/a/log/x"), HasSubstr("b1/t2/a/log: a file, not a directory"));
  EXPECT_THAT(Refusal("b1/t2/a/gone", StatusCode::kNotFound), HasSubstr("no such file"));
  EXPECT_THAT(Refusal("b9/t2/a/log", StatusCode::kNotFound), HasSubstr("b9"));
}

TEST_F(RootedFsTest, PathsThatAreNotPlainComponentsAreRefused) {
  for (const std::string rel : {"", "/etc/passwd", "../outside/secret", "b1/../b1/t2/a/log",
                                "b1//t2/a/log", "./b1/t2/a/log", "b1/t2/a/log/"}) {
    Result<Opened> f = OpenFile(fd_, rel, std::nullopt);
    EXPECT_EQ(f.status().code(), StatusCode::kInvalidArgument) << rel;
  }
  EXPECT_EQ(RemoveTree(fd_, "..").code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(RemoveTree(fd_, "b1/t2").code(), StatusCode::kInvalidArgument);
}

TEST_F(RootedFsTest, ARemovalTakesLinksAwayAndNeverWhatTheyPointTo) {
  fs::create_directory_symlink(outside_, root_ + "/b1/t2/a/to-outside");
  fs::create_symlink(outside_ + "/secret", root_ + "/b1/t2/a/to-secret");
  fs::create_directories(root_ + "/b1/t2/a/deep/er");
  std::ofstream(root_ + "/b1/t2/a/deep/er/f") << "x";
  Result<Fd> t2 = OpenDir(fd_, "b1/t2");
  ASSERT_TRUE(t2.ok());
  ASSERT_TRUE(RemoveTree(*t2, "a").ok());
  EXPECT_FALSE(fs::exists(root_ + "/b1/t2/a"));
  EXPECT_TRUE(fs::exists(outside_ + "/secret"));
  // A directory that is a link is removed as a link.
  fs::create_directory_symlink(outside_, root_ + "/b1/t2/link");
  ASSERT_TRUE(RemoveTree(*t2, "link").ok());
  EXPECT_FALSE(fs::exists(fs::symlink_status(root_ + "/b1/t2/link")));
  EXPECT_TRUE(fs::exists(outside_ + "/secret"));
  // And a directory reached through a link is not opened.
  fs::rename(root_ + "/b1", root_ + "/b1.real");
  fs::create_directory_symlink(root_ + "/b1.real", root_ + "/b1");
  EXPECT_THAT(OpenDir(fd_, "b1/t2").status().message(), HasSubstr("b1: a symbolic link"));
  EXPECT_TRUE(RemoveTree(*t2, "gone").ok());  // nothing to remove is no error
  RemoveIfEmpty(fd_, "b1.real");              // not empty: stays
  EXPECT_TRUE(fs::exists(root_ + "/b1.real/t2"));
}

TEST_F(RootedFsTest, HashingStopsWhenAskedOrPastItsDeadline) {
  Result<Opened> f = OpenFile(fd_, "b1/t2/a/log", 10);
  ASSERT_TRUE(f.ok());
  std::atomic<bool> stop = true;
  EXPECT_EQ(HashFile(f->fd, &stop, 0).status().code(), StatusCode::kCancelled);
  stop = false;
  EXPECT_THAT(HashFile(f->fd, &stop, SteadyMs() - 1).status().message(),
              HasSubstr("longer than its time limit"));
  EXPECT_TRUE(HashFile(f->fd, &stop, SteadyMs() + 60'000).ok());
}

}  // namespace
}  // namespace kickoff::rooted
