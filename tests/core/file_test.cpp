// SPDX-License-Identifier: GPL-3.0-or-later
// Atomic writes and interrupts (vox/core/file.hpp): a signal removes the temporary files of the
// live writers and ends the process by that signal; while interrupts are deferred the first
// signal only is recorded (the program saves, then finish_interrupt() ends it), a second one
// ends it at once. Each case runs in a forked child so that the test process survives.

#include "vox/core/file.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "support/files.hpp"

namespace vox {
namespace {

namespace fs = std::filesystem;

/// Names of the files in `dir`, sorted.
std::vector<std::string> names(const fs::path& dir) {
  std::vector<std::string> v;
  for (const auto& e : fs::directory_iterator(dir)) v.push_back(e.path().filename().string());
  std::sort(v.begin(), v.end());
  return v;
}

/// Run `body` in a forked child (it must not return; _exit(99) when it does) and return the
/// child's wait status.
int in_child(const std::function<void()>& body) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    try {
      body();
    } catch (...) {
      ::_exit(98);
    }
    ::_exit(99);
  }
  int st = 0;
  ::waitpid(pid, &st, 0);
  return st;
}

TEST(InterruptCleanup, ASignalRemovesTheTemporaryFileOfALiveWriterAndEndsTheProgram) {
  for (const int sig : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(sig);
    test::TempDir d;
    const int st = in_child([&] {
      install_interrupt_cleanup();
      write_file_atomic(d / "done.txt", "kept");
      AtomicFileWriter a(d / "a.bin"), b(d / "b.bin");
      a.append("half written");
      if (names(d.path()).size() != 3) ::_exit(97);  // done.txt and two temporaries
      ::raise(sig);
    });
    ASSERT_TRUE(WIFSIGNALED(st)) << "status " << st;
    EXPECT_EQ(WTERMSIG(st), sig);
    EXPECT_EQ(names(d.path()), std::vector<std::string>{"done.txt"});
    EXPECT_EQ(test::slurp(d / "done.txt"), "kept");
  }
}

TEST(InterruptCleanup, DeferredTheFirstSignalLetsTheProgramSaveThenEndsIt) {
  test::TempDir d;
  const int st = in_child([&] {
    install_interrupt_cleanup();
    DeferInterrupts defer;
    if (interrupt_requested() != 0) ::_exit(96);
    ::raise(SIGTERM);
    if (interrupt_requested() != SIGTERM) ::_exit(95);
    write_file_atomic(d / "progress.csv", "saved");  // the save after the signal
    AtomicFileWriter live(d / "live.bin");
    live.append("x");
    finish_interrupt();
  });
  ASSERT_TRUE(WIFSIGNALED(st)) << "status " << st;
  EXPECT_EQ(WTERMSIG(st), SIGTERM);
  EXPECT_EQ(names(d.path()), std::vector<std::string>{"progress.csv"});
  EXPECT_EQ(test::slurp(d / "progress.csv"), "saved");
}

TEST(InterruptCleanup, ASecondSignalWhileDeferredEndsTheProgramAtOnce) {
  test::TempDir d;
  const int st = in_child([&] {
    install_interrupt_cleanup();
    DeferInterrupts defer;
    ::raise(SIGINT);
    AtomicFileWriter live(d / "live.bin");
    live.append("x");
    ::raise(SIGINT);
    ::_exit(94);  // not reached
  });
  ASSERT_TRUE(WIFSIGNALED(st)) << "status " << st;
  EXPECT_EQ(WTERMSIG(st), SIGINT);
  EXPECT_EQ(names(d.path()), std::vector<std::string>{});
}

TEST(InterruptCleanup, NoSignalNoEffect) {
  test::TempDir d;
  const int st = in_child([&] {
    install_interrupt_cleanup();
    install_interrupt_cleanup();  // idempotent
    {
      DeferInterrupts defer;
      write_file_atomic(d / "x", "1");
    }
    finish_interrupt();  // nothing recorded: returns
    ::_exit(interrupt_requested() == 0 ? 0 : 93);
  });
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_EQ(WEXITSTATUS(st), 0);
  EXPECT_EQ(names(d.path()), std::vector<std::string>{"x"});
}

TEST(AtomicFileWriter, WithoutCommitLeavesNothingAndCommitReplacesTheFile) {
  test::TempDir d;
  write_file_atomic(d / "f", "old");
  {
    AtomicFileWriter w(d / "f");
    w.append("new, abandoned");
  }
  EXPECT_EQ(names(d.path()), std::vector<std::string>{"f"});
  EXPECT_EQ(test::slurp(d / "f"), "old");
  const std::size_t before = commit_count();
  AtomicFileWriter w(d / "f");
  w.append("new");
  w.commit();
  EXPECT_EQ(commit_count(), before + 1);
  EXPECT_EQ(test::slurp(d / "f"), "new");
  EXPECT_EQ(names(d.path()), std::vector<std::string>{"f"});
}

}  // namespace
}  // namespace vox
