#include "surf/common/folder_lock.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace surf {
namespace {

// A descriptor this process has open on the same file as `target` whose open file description holds the lock
// (flock succeeds on it: it is that description's lock already), or -1. flock locks belong to the description,
// so a child's fresh open of the folder conflicts with the parent's lock even though it is the same holder.
int inherited_holder(int target) {
  struct stat want;
  if (fstat(target, &want) != 0) return -1;
  DIR* fds = opendir("/proc/self/fd");
  if (!fds) return -1;
  const int listing = dirfd(fds);
  int found = -1;
  while (const dirent* e = readdir(fds)) {
    char* end = nullptr;
    const long fd = std::strtol(e->d_name, &end, 10);
    if (end == e->d_name || *end != '\0' || fd == target || fd == listing) continue;
    struct stat have;
    if (fstat(static_cast<int>(fd), &have) != 0 || have.st_dev != want.st_dev || have.st_ino != want.st_ino)
      continue;
    if (flock(static_cast<int>(fd), LOCK_EX | LOCK_NB) == 0) {
      found = static_cast<int>(fd);
      break;
    }
  }
  closedir(fds);
  return found;
}

}  // namespace

FolderLock::FolderLock(const std::string& folder) {
  fd_ = open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd_ < 0) throw std::runtime_error("cannot open " + folder + " to lock it: " + std::strerror(errno));
  if (flock(fd_, LOCK_EX | LOCK_NB) == 0) return;
  const int error = errno;
  if (error == EWOULDBLOCK && inherited_holder(fd_) >= 0) {
    close(fd_);  // the inherited descriptor keeps the lock; it is not ours to close
    fd_ = -1;
    inherited_ = true;
    return;
  }
  close(fd_);
  fd_ = -1;
  if (error == EWOULDBLOCK)
    throw FolderInUse(folder + " is in use by another process, which holds a lock on it (`fuser -v " + folder +
                      "` lists it); nothing was changed");
  throw std::runtime_error("cannot lock " + folder + ": " + std::strerror(error));
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) close(fd_);  // closing the only descriptor of its description releases the lock
}

}  // namespace surf
