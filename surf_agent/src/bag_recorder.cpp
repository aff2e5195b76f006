#include "bag_recorder.h"

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <stdexcept>
#include <thread>

namespace surf_agent {

BagRecorder::BagRecorder(const std::string& bag_path, const std::vector<std::string>& topics) : path_(bag_path) {
  std::vector<std::string> args = {"rosbag", "record", "--quiet", "--buffsize=1024", "--output-name=" + bag_path,
                                   "__name:=run_recorder"};
  args.insert(args.end(), topics.begin(), topics.end());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_ = ::fork();
  if (pid_ < 0) throw std::runtime_error("cannot fork for `rosbag record`");
  if (pid_ == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGINT);  // the recorder closes its bag if the agent dies
    ::execvp("rosbag", argv.data());
    ::_exit(127);
  }
}

BagRecorder::~BagRecorder() { stop(); }

void BagRecorder::stop() {
  if (pid_ <= 0) return;
  ::kill(pid_, SIGINT);
  int status = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (::waitpid(pid_, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  pid_ = -1;
}

}  // namespace surf_agent
