// An exclusive lock on a run folder for as long as the object lives, so two processes never run (resume, write)
// the same run at once: an flock on the folder itself (no lock file), released by the kernel however the process
// ends. A lock the process already holds through another descriptor (one inherited from scripts/multiseed, which
// locks each run folder and starts surf_run with that descriptor open, or another FolderLock of the process)
// counts as its own; any other holder makes the constructor throw FolderInUse.
#pragma once

#include <stdexcept>
#include <string>

namespace surf {

class FolderInUse : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class FolderLock {
 public:
  // folder must exist. Throws FolderInUse when another process holds it, std::runtime_error if it cannot be opened.
  explicit FolderLock(const std::string& folder);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  // True when the lock is held through another descriptor of the process rather than one this object opened.
  bool inherited() const { return inherited_; }

 private:
  int fd_ = -1;
  bool inherited_ = false;
};

}  // namespace surf
