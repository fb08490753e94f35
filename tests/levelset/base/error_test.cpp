// The one error type: its kind and its context in what().
#include "levelset/base/error.h"

#include "levelset/base/atomic_file.h"
#include "levelset/base/interrupter.h"

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

using namespace levelset;

TEST(Error, WhatNamesTheFileLineOffsetAndSurfel) {
  const Error e = bad_input("zero normal", {.file = "m.xyzn", .line = 12});
  EXPECT_EQ(e.kind(), ErrorKind::BadInput);
  EXPECT_STREQ(e.what(), "m.xyzn: line 12: zero normal");
  EXPECT_EQ(e.message(), "zero normal");
  EXPECT_STREQ(Error(ErrorKind::Internal, "x", {.file = "a.sfl", .byte_offset = 40, .surfel = 3}).what(),
               "a.sfl: byte 40: surfel 3: x");
  EXPECT_STREQ(usage_error("no").what(), "no");
  EXPECT_EQ(to_string(ErrorKind::Usage), "usage");
}

TEST(Error, CancelledIsAnErrorOfItsOwnKindNotARuntimeError) {
  struct Stop : Interrupter {
    bool was_interrupted(double) override { return true; }
  } stop;
  try {
    check_interrupt(&stop);
    FAIL() << "not cancelled";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Cancelled);
  }
  EXPECT_FALSE((std::is_base_of_v<std::runtime_error, Cancelled>));
}

TEST(AtomicFile, WritesWholeFilesAndLeavesNoTemporary) {
  const auto dir = std::filesystem::temp_directory_path() / ("levelset_atomic_file_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto target = dir / "out.txt";
  write_file_atomically(target, "first");
  write_file_atomically(target, "second");
  std::ifstream in(target);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), "second");
  {
    AtomicFile unfinished(target);
    unfinished.write("half");
    EXPECT_EQ(unfinished.temporary_path().extension(), ".txt"); // the format-giving extension kept
  } // never committed: the old file stays, the temporary goes
  std::ifstream again(target);
  std::stringstream kept;
  kept << again.rdbuf();
  EXPECT_EQ(kept.str(), "second");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), std::filesystem::directory_iterator()), 1);
  EXPECT_THROW(write_file_atomically(dir / "no" / "such" / "folder.txt", "x"), Error);
  // A FIFO (or a device node) is never replaced by a regular file.
  const auto fifo = dir / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  try {
    write_file_atomically(fifo, "x");
    ADD_FAILURE() << "wrote onto a FIFO";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Usage);
    EXPECT_NE(std::string(e.what()).find("pipe: exists and is not a regular file"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(std::filesystem::is_fifo(fifo));
  std::filesystem::remove_all(dir);
}
