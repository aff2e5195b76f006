// FolderLock (surf_run's lock on its run folder): it excludes other processes while it lives and releases on
// destruction; another holder makes it throw FolderInUse naming the folder; a lock inherited from the parent
// (scripts/multiseed's on each run) counts as the child's own, but a mere descriptor of the folder does not.
#include "surf/common/folder_lock.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <string>

namespace surf {
namespace {

namespace fs = std::filesystem;

class FolderLockTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char name[] = "/tmp/folder_lock_test_XXXXXX";
    ASSERT_NE(mkdtemp(name), nullptr);
    folder_ = name;
  }
  void TearDown() override { fs::remove_all(folder_); }

  // Exit status of a child process that runs body (its return value) and exits at once.
  template <typename Body>
  int in_child(Body body) {
    const pid_t pid = fork();
    if (pid == 0) _exit(body());
    int status = 0;
    waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 100;
  }

  // 0 when another process can take the lock now, 1 when it cannot.
  int another_process_can_lock() {
    return in_child([&] {
      const int fd = open(folder_.c_str(), O_RDONLY | O_DIRECTORY);
      return flock(fd, LOCK_EX | LOCK_NB) == 0 ? 0 : 1;
    });
  }

  std::string folder_;
};

TEST_F(FolderLockTest, ExcludesOthersWhileItLivesAndReleasesAfter) {
  {
    FolderLock lock(folder_);
    EXPECT_FALSE(lock.inherited());
    EXPECT_EQ(another_process_can_lock(), 1);
  }
  EXPECT_EQ(another_process_can_lock(), 0);
}

TEST_F(FolderLockTest, AnotherHolderMakesItThrowNamingTheFolder) {
  int ready[2], release[2];
  ASSERT_EQ(pipe(ready), 0);
  ASSERT_EQ(pipe(release), 0);
  const pid_t holder = fork();
  if (holder == 0) {
    const int fd = open(folder_.c_str(), O_RDONLY | O_DIRECTORY);
    const char ok = flock(fd, LOCK_EX | LOCK_NB) == 0 ? 'y' : 'n';
    if (write(ready[1], &ok, 1) != 1) _exit(2);
    char c;
    if (read(release[0], &c, 1) < 0) _exit(2);
    _exit(0);
  }
  char ok = 0;
  ASSERT_EQ(read(ready[0], &ok, 1), 1);
  ASSERT_EQ(ok, 'y');
  const int unlocked = open(folder_.c_str(), O_RDONLY | O_DIRECTORY);  // a descriptor without the lock
  try {
    FolderLock lock(folder_);
    ADD_FAILURE() << "locked a folder another process holds";
  } catch (const FolderInUse& e) {
    EXPECT_NE(std::string(e.what()).find(folder_ + " is in use by another process"), std::string::npos) << e.what();
  }
  close(unlocked);
  ASSERT_EQ(write(release[1], "x", 1), 1);
  waitpid(holder, nullptr, 0);
  FolderLock lock(folder_);  // free again once the holder has gone
  EXPECT_FALSE(lock.inherited());
}

TEST_F(FolderLockTest, ALockInheritedFromTheParentIsTheChildsOwn) {
  const int fd = open(folder_.c_str(), O_RDONLY | O_DIRECTORY);  // no O_CLOEXEC: children keep it, as in bash
  ASSERT_EQ(flock(fd, LOCK_EX | LOCK_NB), 0);
  EXPECT_EQ(in_child([&] {
              try {
                FolderLock lock(folder_);
                return lock.inherited() ? 0 : 2;
              } catch (...) {
                return 3;
              }
            }),
            0);
  EXPECT_EQ(another_process_can_lock(), 1) << "the child's lock going must leave the parent's in place";
  close(fd);
  EXPECT_EQ(another_process_can_lock(), 0);
}

TEST_F(FolderLockTest, AMissingFolderIsAnError) {
  EXPECT_THROW(FolderLock(folder_ + "/absent"), std::runtime_error);
}

}  // namespace
}  // namespace surf
