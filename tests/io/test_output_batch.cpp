// the atomic file batch and its rules (no non-regular output replaced, no link followed, no temporary
// outliving a signal), the output directory's checks, the stale-output clean-up and the runtime's
// own files (lock, trace) refusing links and FIFOs.
#include <gtest/gtest.h>
#include <pthread.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "grindforce/io/directory_lock.hpp"
#include "grindforce/io/output_batch.hpp"
#include "grindforce/io/output_manifest.hpp"
#include "grindforce/runtime/trace_writer.hpp"
#include "support/test_support.hpp"

namespace {

namespace fs = std::filesystem;
using grindforce::io::OutputBatch;
using grindforce::test::read_bytes;

// this file's temp directories are named grindforce-output-TEST-...
struct TempDir : grindforce::test::TempDir {
  TempDir() : grindforce::test::TempDir("grindforce-output-") {}
};

// the names of the entries of a directory, sorted
std::vector<std::string> entries_of(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// committed files are in place with their content, and nothing else is left in the directory
TEST(OutputBatchFiles, CommitWritesEveryFile) {
  const TempDir dir;
  {
    grindforce::io::OutputBatch batch;
    batch.add(dir.path() / "trace.csv", "t\n0\n");
    batch.add(dir.path() / "metrics.json", "{}\n");
    EXPECT_FALSE(fs::exists(dir.path() / "trace.csv"));
    EXPECT_FALSE(fs::exists(dir.path() / "metrics.json"));
    batch.commit();
  }
  EXPECT_EQ(entries_of(dir.path()), (std::vector<std::string>{"metrics.json", "trace.csv"}));
  EXPECT_EQ(read_bytes(dir.path() / "trace.csv"), "t\n0\n");
  EXPECT_EQ(read_bytes(dir.path() / "metrics.json"), "{}\n");
}

// a commit replaces an existing file whole
TEST(OutputBatchFiles, CommitReplacesAnExistingFile) {
  const TempDir dir;
  std::ofstream(dir.path() / "compare.csv", std::ios::binary) << "an older and much longer content\n";
  grindforce::io::OutputBatch batch;
  batch.add(dir.path() / "compare.csv", std::string("new\0bytes", 9));
  EXPECT_EQ(read_bytes(dir.path() / "compare.csv"), "an older and much longer content\n");
  batch.commit();
  EXPECT_EQ(read_bytes(dir.path() / "compare.csv"), std::string("new\0bytes", 9));
  EXPECT_EQ(entries_of(dir.path()), std::vector<std::string>{"compare.csv"});
}

// a batch destroyed without commit leaves neither target nor temporary file
TEST(OutputBatchFiles, UncommittedBatchLeavesNothing) {
  const TempDir dir;
  {
    grindforce::io::OutputBatch batch;
    batch.add(dir.path() / "trace.csv", "t\n0\n");
    batch.add(dir.path() / "metrics.json", "{}\n");
    EXPECT_FALSE(entries_of(dir.path()).empty());
  }
  EXPECT_TRUE(entries_of(dir.path()).empty());
}

// add() into a directory that does not exist throws naming the path and leaves nothing
TEST(OutputBatchFiles, AddIntoMissingDirectoryThrows) {
  const TempDir dir;
  const fs::path target = dir.path() / "no-such-dir" / "trace.csv";
  {
    grindforce::io::OutputBatch batch;
    try {
      batch.add(target, "t\n");
      ADD_FAILURE() << "add() into a missing directory did not throw";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(target.string()), std::string::npos) << e.what();
    }
    EXPECT_NO_THROW(batch.commit());
  }
  EXPECT_FALSE(fs::exists(dir.path() / "no-such-dir"));
  EXPECT_TRUE(entries_of(dir.path()).empty());
}

// a failing add() after a good one, then destruction, leaves the good one's staging removed too
TEST(OutputBatchFiles, FailureAfterAGoodAddLeavesNothing) {
  const TempDir dir;
  {
    grindforce::io::OutputBatch batch;
    batch.add(dir.path() / "compare.csv", "a,b\n");
    EXPECT_THROW(batch.add(dir.path() / "missing" / "compare.md", "# x\n"), std::runtime_error);
  }
  EXPECT_TRUE(entries_of(dir.path()).empty());
}

// a target that is a directory is refused when staged, and when it became one after staging, before
// any file is renamed into place
TEST(OutputBatchFiles, DirectoryTargetIsRefusedBeforeAnyRename) {
  const TempDir dir;
  fs::create_directories(dir.path() / "b.md" / "inside");
  {
    grindforce::io::OutputBatch batch;
    batch.add(dir.path() / "a.csv", "a\n");
    EXPECT_THROW(batch.add(dir.path() / "b.md", "# b\n"), std::runtime_error);
    batch.add(dir.path() / "c.md", "# c\n");
    fs::create_directories(dir.path() / "c.md" / "inside");
    EXPECT_THROW(batch.commit(), std::runtime_error);
  }
  EXPECT_FALSE(fs::exists(dir.path() / "a.csv"));
  EXPECT_EQ(entries_of(dir.path()), (std::vector<std::string>{"b.md", "c.md"}));
}

// the message of a refused output: its path, and what the rule is
void expect_refused(const std::function<void()>& write, const fs::path& path) {
  try {
    write();
    ADD_FAILURE() << path << " was not refused";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), path.string() + ": not a regular file; refusing to replace it");
  }
}

// a FIFO, a device (as root) or a symbolic link at a target is refused when staged, and one that
// appears after staging is refused by commit() before any rename: the FIFO and the device stay, the
// link stays a link and its target keeps its bytes, nothing is staged
TEST(OutputBatchFiles, RefusesToReplaceANonRegularFile) {
  const TempDir dir;
  ASSERT_EQ(::mkfifo((dir.path() / "fifo.csv").c_str(), 0644), 0);
  std::ofstream(dir.path() / "victim", std::ios::binary) << "keep\n";
  fs::create_symlink(dir.path() / "victim", dir.path() / "link.csv");
  std::vector<std::string> targets{"fifo.csv", "link.csv"};
  if (::geteuid() == 0 && ::mknod((dir.path() / "null").c_str(), S_IFCHR | 0666, makedev(1, 3)) == 0)
    targets.push_back("null");
  for (const auto& name : targets) {
    OutputBatch batch;
    expect_refused([&] { batch.add(dir.path() / name, "x\n"); }, dir.path() / name);
  }
  {
    OutputBatch batch;
    batch.add(dir.path() / "a.csv", "a\n");
    batch.add(dir.path() / "late.csv", "b\n");
    fs::create_symlink(dir.path() / "victim", dir.path() / "late.csv");
    expect_refused([&] { batch.commit(); }, dir.path() / "late.csv");
  }
  EXPECT_FALSE(fs::exists(dir.path() / "a.csv"));
  EXPECT_TRUE(fs::is_fifo(fs::symlink_status(dir.path() / "fifo.csv")));
  EXPECT_TRUE(fs::is_symlink(dir.path() / "link.csv"));
  EXPECT_EQ(read_bytes(dir.path() / "victim"), "keep\n");
  for (const auto& name : entries_of(dir.path())) EXPECT_EQ(name.find(".tmp-"), std::string::npos) << name;
}

// a symbolic link planted at a staging file's name is not written through: it is replaced by the
// staged file, its target keeps its bytes
TEST(OutputBatchFiles, DoesNotFollowASymlinkAtTheStagingName) {
  const TempDir dir;
  std::ofstream(dir.path() / "victim", std::ios::binary) << "keep\n";
  const fs::path target = dir.path() / "a.csv";
  fs::create_symlink(dir.path() / "victim", target.string() + ".tmp-" + std::to_string(::getpid()));
  {
    OutputBatch batch;
    batch.add(target, "mine\n");
    batch.commit();
  }
  EXPECT_EQ(read_bytes(target), "mine\n");
  EXPECT_EQ(read_bytes(dir.path() / "victim"), "keep\n");
  EXPECT_EQ(entries_of(dir.path()), (std::vector<std::string>{"a.csv", "victim"}));
}

// SIGINT, SIGTERM or SIGHUP while files are staged (in a child process that raises it): the staged
// temporaries are removed, nothing is renamed into place, the child exits 128 + the signal
TEST(OutputBatchFiles, SignalWhileStagedRemovesTheTemporaries) {
  for (const int signal : {SIGINT, SIGTERM, SIGHUP}) {
    SCOPED_TRACE(signal);
    const TempDir dir;
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      OutputBatch batch;
      batch.add(dir.path() / "trace.csv", std::string(1 << 20, 'x'));
      batch.add(dir.path() / "metrics.json", "{}\n");
      ::raise(signal);
      ::_exit(0);
    }
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 128 + signal);
    EXPECT_TRUE(entries_of(dir.path()).empty()) << entries_of(dir.path()).front();
  }
}

// a signal during commit() waits for the whole batch: every file is in place, none is staged
TEST(OutputBatchFiles, SignalDuringCommitLandsAfterTheWholeBatch) {
  const TempDir dir;
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    OutputBatch batch;
    batch.add(dir.path() / "a.csv", "a\n");
    batch.add(dir.path() / "b.csv", "b\n");
    // the signal arrives while commit() holds it: as though it came between the two renames
    sigset_t set, old;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    ::pthread_sigmask(SIG_BLOCK, &set, &old);
    ::raise(SIGINT);
    ::pthread_sigmask(SIG_SETMASK, &old, nullptr);
    ::_exit(3);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_TRUE(entries_of(dir.path()).empty());
}

// the output directory is checked before the work: one under a regular file cannot be made, one
// holding a FIFO where an output goes is refused; a good one is made, and left with nothing in it
TEST(OutputDirectory, IsCheckedBeforeTheWork) {
  const TempDir dir;
  std::ofstream(dir.path() / "file", std::ios::binary) << "x";
  EXPECT_THROW(
      {
        try {
          grindforce::io::prepare_output_directory(dir.path() / "file" / "sub");
        } catch (const std::runtime_error& e) {
          EXPECT_NE(std::string(e.what()).find("file/sub: cannot create the output directory"), std::string::npos)
              << e.what();
          throw;
        }
      },
      std::runtime_error);
  EXPECT_THROW(grindforce::io::prepare_output_directory(dir.path() / "file"), std::runtime_error);
  fs::create_directories(dir.path() / "out");
  ASSERT_EQ(::mkfifo((dir.path() / "out" / "trace.csv").c_str(), 0644), 0);
  expect_refused(
      [&] { grindforce::io::prepare_output_directory(dir.path() / "out", {dir.path() / "out" / "trace.csv"}); },
      dir.path() / "out" / "trace.csv");
  grindforce::io::prepare_output_directory(dir.path() / "new" / "deep", {dir.path() / "new" / "deep" / "trace.csv"});
  EXPECT_TRUE(fs::is_directory(dir.path() / "new" / "deep"));
  EXPECT_TRUE(entries_of(dir.path() / "new" / "deep").empty());
}

// a run's folder inside the output directory is made part by part, never through a symbolic link
TEST(OutputDirectory, SubfoldersAreNeverMadeThroughASymlink) {
  const TempDir dir;
  fs::create_directories(dir.path() / "out");
  fs::create_directories(dir.path() / "elsewhere");
  fs::create_directory_symlink(dir.path() / "elsewhere", dir.path() / "out" / "scenario");
  EXPECT_THROW(grindforce::io::make_directories_inside(dir.path() / "out", fs::path("scenario") / "cic"),
               std::runtime_error);
  EXPECT_TRUE(entries_of(dir.path() / "elsewhere").empty());
  const fs::path outside = fs::path("..") / "x";
  EXPECT_THROW(grindforce::io::make_directories_inside(dir.path() / "out", outside), std::invalid_argument);
  grindforce::io::make_directories_inside(dir.path() / "out", fs::path("other") / "cic");
  EXPECT_TRUE(fs::is_directory(dir.path() / "out" / "other" / "cic"));
}

// the stale-output clean-up never descends into or through a symbolic link: a listed file under a
// folder that is now a link to outside, and a listed file that is now a link, are left alone with
// what they point to; a listed regular file goes, with the folder it leaves empty
TEST(OutputManifest, CleanupDoesNotFollowASymlinkedFolder) {
  const TempDir dir;
  const fs::path out = dir.path() / "out";
  fs::create_directories(out / "gone");
  fs::create_directories(dir.path() / "outside");
  std::ofstream(dir.path() / "outside" / "trace.csv", std::ios::binary) << "keep\n";
  std::ofstream(out / "gone" / "trace.csv", std::ios::binary) << "old\n";
  fs::create_directory_symlink(dir.path() / "outside", out / "linked");
  fs::create_symlink(dir.path() / "outside" / "trace.csv", out / "link.csv");
  const std::string listed = "gone/trace.csv\nlinked/trace.csv\nlink.csv\n";
  std::ofstream(out / grindforce::io::kManifestName, std::ios::binary) << listed;
  grindforce::io::replace_outputs(out, {});
  EXPECT_EQ(read_bytes(dir.path() / "outside" / "trace.csv"), "keep\n");
  EXPECT_TRUE(fs::is_symlink(out / "linked"));
  EXPECT_TRUE(fs::is_symlink(out / "link.csv"));
  EXPECT_FALSE(fs::exists(out / "gone"));
  EXPECT_EQ(read_bytes(out / grindforce::io::kManifestName), "");
}

// a manifest that already lists exactly the run's files stays as it is (the same file, not
// rewritten); one that lists others is replaced, and so is one a figure is added to
TEST(OutputManifest, IsRewrittenOnlyWhenItsListChanges) {
  const TempDir dir;
  const fs::path out = dir.path() / "out";
  fs::create_directories(out);
  const fs::path manifest = out / grindforce::io::kManifestName;
  const auto inode = [&] {
    struct stat st {};
    EXPECT_EQ(::stat(manifest.c_str(), &st), 0);
    return st.st_ino;
  };
  for (const char* name : {"trace.csv", "metrics.json", "old.png"}) std::ofstream(out / name) << name;
  grindforce::io::replace_outputs(out, {out / "trace.csv", out / "metrics.json", out / "old.png"});
  const auto first = inode();
  grindforce::io::replace_outputs(out, {out / "metrics.json", out / "trace.csv", out / "old.png"});
  EXPECT_EQ(inode(), first) << "an unchanged manifest was rewritten";
  grindforce::io::replace_outputs(out, {out / "trace.csv", out / "metrics.json"});
  EXPECT_NE(inode(), first);
  EXPECT_EQ(read_bytes(manifest), "metrics.json\ntrace.csv\n");
  EXPECT_FALSE(fs::exists(out / "old.png"));
  const auto second = inode();
  std::ofstream(out / "force.png") << "png";
  grindforce::io::add_outputs(out, {out / "force.png"});
  EXPECT_NE(inode(), second);
  EXPECT_EQ(read_bytes(manifest), "force.png\nmetrics.json\ntrace.csv\n");
  const auto third = inode();
  grindforce::io::add_outputs(out, {out / "force.png"});
  EXPECT_EQ(inode(), third);
}

// a manifest that is itself a symbolic link is not read: what it points to lists nothing of ours
TEST(OutputManifest, SymlinkedManifestIsNotRead) {
  const TempDir dir;
  const fs::path out = dir.path() / "out";
  fs::create_directories(out);
  std::ofstream(out / "keep.csv", std::ios::binary) << "keep\n";
  std::ofstream(dir.path() / "list", std::ios::binary) << "keep.csv\n";
  fs::create_symlink(dir.path() / "list", out / grindforce::io::kManifestName);
  EXPECT_TRUE(grindforce::io::read_manifest(out).empty());
  EXPECT_THROW(grindforce::io::replace_outputs(out, {}), std::runtime_error);
  EXPECT_EQ(read_bytes(out / "keep.csv"), "keep\n");
  EXPECT_EQ(read_bytes(dir.path() / "list"), "keep.csv\n");
}

// the lock file and the runtime's trace, at a symbolic link or a FIFO: refused, never opened through
TEST(OutputRuntimeFiles, LockAndTraceRefuseSymlinksAndFifos) {
  const TempDir dir;
  std::ofstream(dir.path() / "victim", std::ios::binary) << "keep\n";
  fs::create_symlink(dir.path() / "victim", dir.path() / "run.lock");
  fs::create_symlink(dir.path() / "victim", dir.path() / "trace.csv");
  ASSERT_EQ(::mkfifo((dir.path() / "fifo.lock").c_str(), 0644), 0);
  ASSERT_EQ(::mkfifo((dir.path() / "fifo.csv").c_str(), 0644), 0);
  expect_refused([&] { grindforce::io::DirectoryLock lock(dir.path()); }, dir.path() / "run.lock");
  expect_refused([&] { grindforce::io::DirectoryLock lock(dir.path(), "fifo.lock"); }, dir.path() / "fifo.lock");
  expect_refused([&] { grindforce::runtime::TraceWriter w((dir.path() / "trace.csv").string()); },
                 dir.path() / "trace.csv");
  expect_refused([&] { grindforce::runtime::TraceWriter w((dir.path() / "fifo.csv").string()); },
                 dir.path() / "fifo.csv");
  EXPECT_EQ(read_bytes(dir.path() / "victim"), "keep\n");
}

// one target cannot be staged twice in a batch
TEST(OutputBatchFiles, SameTargetTwiceIsRefused) {
  const TempDir dir;
  {
    grindforce::io::OutputBatch batch;
    batch.add(dir.path() / "a.csv", "1\n");
    EXPECT_THROW(batch.add(dir.path() / "a.csv", "2\n"), std::runtime_error);
  }
  EXPECT_TRUE(entries_of(dir.path()).empty());
}

// a file opened in a batch is written piece by piece and committed whole: before its close() the
// commit is refused and moves nothing into place (the batch's other file neither); after, every
// piece is there in order
TEST(OutputBatchFiles, OpenedFileIsCommittedWholeOnceClosed) {
  const TempDir dir;
  {
    OutputBatch batch;
    grindforce::io::StagedFile& file = batch.open(dir.path() / "trace.csv");
    batch.add(dir.path() / "metrics.json", "{}\n");
    file.append("t\n");
    file.append("0\n");
    file.sync();
    file.append(std::string(100000, 'x'));
    EXPECT_TRUE(file.is_open());
    EXPECT_EQ(file.target(), dir.path() / "trace.csv");
    try {
      batch.commit();
      ADD_FAILURE() << "a file still being written was committed";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("trace.csv: still being written"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(dir.path() / "trace.csv"));
    EXPECT_FALSE(fs::exists(dir.path() / "metrics.json"));
    file.close();
    EXPECT_FALSE(file.is_open());
    EXPECT_NO_THROW(file.close());
    batch.commit();
  }
  EXPECT_EQ(entries_of(dir.path()), (std::vector<std::string>{"metrics.json", "trace.csv"}));
  EXPECT_EQ(read_bytes(dir.path() / "trace.csv"), "t\n0\n" + std::string(100000, 'x'));
}

// a write that fails part-way (a file-size limit of 4 kB) is kept and reported by close(), naming
// the file and the reason; nothing is written after it, the batch refuses to commit the file even
// once closed, and leaves nothing behind
TEST(OutputBatchFiles, AFailedPieceIsReportedAtClose) {
  const TempDir dir;
  struct rlimit old {};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  const auto old_xfsz = std::signal(SIGXFSZ, SIG_IGN);
  struct rlimit small = old;
  small.rlim_cur = 4096;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  {
    OutputBatch batch;
    grindforce::io::StagedFile& file = batch.open(dir.path() / "joints.csv");
    file.append(std::string(1000, 'a'));
    file.append(std::string(10000, 'b'));
    file.append("never");
    const fs::path temp = (dir.path() / "joints.csv").string() + ".tmp-" + std::to_string(::getpid());
    EXPECT_EQ(fs::file_size(temp), 4096U) << "written up to the limit, and nothing after the failure";
    try {
      file.close();
      ADD_FAILURE() << "a failed write was not reported";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find((dir.path() / "joints.csv").string() + ": write failed: File too large"),
                std::string::npos)
          << e.what();
    }
    EXPECT_FALSE(file.is_open());
    EXPECT_TRUE(file.failed());
    try {
      batch.commit();
      ADD_FAILURE() << "a file whose write failed was committed";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("joints.csv: its write failed"), std::string::npos) << e.what();
    }
  }
  ::setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, old_xfsz);
  EXPECT_TRUE(entries_of(dir.path()).empty());
}

}  // namespace
