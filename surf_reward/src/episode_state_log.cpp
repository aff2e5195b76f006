#include "episode_state_log.h"

#include <ros/serialization.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "surf/common/check.h"

namespace surf_reward {
namespace fs = std::filesystem;

EpisodeStateLog::EpisodeStateLog(std::string dir) : dir_(std::move(dir)) { fs::create_directories(dir_); }

std::string EpisodeStateLog::path(uint64_t episode) const { return dir_ + "/" + std::to_string(episode) + ".states"; }

namespace {

// Writes the records of `states` to `file` (mode "ab" or "wb") and syncs it; throws when that fails.
void write_states(const std::string& file, const char* mode, const std::vector<const surf_msgs::SimState*>& states) {
  std::vector<uint8_t> bytes;
  for (const auto* s : states) {
    const uint32_t length = ros::serialization::serializationLength(*s);
    const size_t at = bytes.size();
    bytes.resize(at + 4 + length);
    std::memcpy(bytes.data() + at, &length, 4);
    ros::serialization::OStream stream(bytes.data() + at + 4, length);
    ros::serialization::serialize(stream, *s);
  }
  std::FILE* f = std::fopen(file.c_str(), mode);
  if (!f) throw std::runtime_error("cannot open " + file + " for writing");
  const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size() && std::fflush(f) == 0 &&
                  ::fsync(fileno(f)) == 0;
  std::fclose(f);
  if (!ok) throw std::runtime_error("cannot write " + file);
}

}  // namespace

void EpisodeStateLog::append(uint64_t episode, const std::vector<const surf_msgs::SimState*>& states) {
  if (!states.empty()) write_states(path(episode), "ab", states);
}

std::vector<surf_msgs::SimState> EpisodeStateLog::read(uint64_t episode, std::string* warning) const {
  std::vector<surf_msgs::SimState> out;
  const std::string file = path(episode);
  std::ifstream in(file, std::ios::binary);
  if (!in) return out;
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto* data = reinterpret_cast<const uint8_t*>(bytes.data());
  size_t at = 0;
  while (at < bytes.size()) {
    uint32_t length = 0;
    if (bytes.size() - at >= 4) std::memcpy(&length, data + at, 4);
    if (bytes.size() - at < 4 || bytes.size() - at - 4 < length) {
      if (warning) *warning = surf::str(file, ": dropped a torn last record at byte ", at);
      break;
    }
    surf_msgs::SimState s;
    try {
      ros::serialization::IStream stream(const_cast<uint8_t*>(data + at + 4), length);
      ros::serialization::deserialize(stream, s);
    } catch (const std::exception& e) {
      throw std::runtime_error(surf::str(file, ": unreadable state at byte ", at, ": ", e.what()));
    }
    out.push_back(std::move(s));
    at += 4 + size_t(length);
  }
  return out;
}

void EpisodeStateLog::truncate(uint64_t episode, size_t count) {
  std::string torn;
  std::vector<surf_msgs::SimState> states = read(episode, &torn);
  if (states.size() <= count && torn.empty()) return;
  if (states.size() > count) states.resize(count);
  std::vector<const surf_msgs::SimState*> pointers;
  for (const auto& s : states) pointers.push_back(&s);
  // Under a temporary name, then renamed over the file: a crash leaves the old file or the new one.
  const std::string file = path(episode), next = file + ".tmp";
  write_states(next, "wb", pointers);
  fs::rename(next, file);
}

void EpisodeStateLog::remove(uint64_t episode) { fs::remove(path(episode)); }

void EpisodeStateLog::remove_before(uint64_t episode) {
  for (const auto& entry : fs::directory_iterator(dir_)) {
    const std::string name = entry.path().filename().string();
    if (entry.path().extension() != ".states") continue;
    try {
      size_t used = 0;
      const unsigned long long e = std::stoull(name, &used);
      if (name.substr(used) == ".states" && e < episode) fs::remove(entry.path());
    } catch (const std::exception&) {
      // not one of ours
    }
  }
}

}  // namespace surf_reward
