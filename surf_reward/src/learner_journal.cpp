#include "learner_journal.h"

#include <ros/serialization.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "surf/common/check.h"

namespace surf_reward {
namespace {

// Record: kind (1 byte), payload length (u32), payload, checksum (u32): FNV-1a 32 of the kind byte and the
// payload. Journals written before the kind was covered hold FNV-1a of the payload alone and are still read;
// in a new journal a flipped kind byte matches neither (it once passed and decoded the payload as another kind).
uint32_t fnv1a(const uint8_t* data, size_t size, uint32_t h = 2166136261u) {
  for (size_t i = 0; i < size; ++i) h = (h ^ data[i]) * 16777619u;
  return h;
}

uint32_t record_checksum(uint8_t kind, const uint8_t* payload, size_t size) {
  return fnv1a(payload, size, fnv1a(&kind, 1));
}

template <typename M>
std::vector<uint8_t> serialize(const M& message) {
  std::vector<uint8_t> out(ros::serialization::serializationLength(message));
  ros::serialization::OStream stream(out.data(), static_cast<uint32_t>(out.size()));
  ros::serialization::serialize(stream, message);
  return out;
}

template <typename M>
void deserialize(const uint8_t* data, size_t size, M& message) {
  ros::serialization::IStream stream(const_cast<uint8_t*>(data), static_cast<uint32_t>(size));
  ros::serialization::deserialize(stream, message);
  if (stream.getLength() != 0)
    throw std::runtime_error(surf::str(stream.getLength(), " bytes left after the message (another kind?)"));
}

// Parses records; returns the byte length of the intact prefix.
size_t parse(const std::string& bytes, const std::string& path, std::vector<JournalRecord>* records) {
  size_t at = 0;
  const auto* data = reinterpret_cast<const uint8_t*>(bytes.data());
  while (at < bytes.size()) {
    if (bytes.size() - at < 5) break;
    const uint8_t kind = data[at];
    uint32_t length;
    std::memcpy(&length, data + at + 1, 4);
    if (bytes.size() - at < 9 + size_t(length)) break;  // torn tail
    uint32_t checksum;
    std::memcpy(&checksum, data + at + 5 + length, 4);
    const uint8_t* payload = data + at + 5;
    if (record_checksum(kind, payload, length) != checksum && fnv1a(payload, length) != checksum) {
      if (at + 9 + size_t(length) == bytes.size()) break;  // the last record, half written
      throw std::runtime_error(surf::str("journal ", path, ": corrupt record at byte ", at));
    }
    // The run record opens the journal and appears nowhere else (a replay would skip a later one silently).
    if ((at == 0) != (kind == JournalRecord::kRun))
      throw std::runtime_error(surf::str("journal ", path, ": record at byte ", at,
                                         at == 0 ? " is not the run record" : " is a second run record"));
    JournalRecord r;
    try {
      switch (kind) {
        case JournalRecord::kRun: r.run.assign(reinterpret_cast<const char*>(payload), length); break;
        case JournalRecord::kTransitions: deserialize(payload, length, r.transitions); break;
        case JournalRecord::kRound: deserialize(payload, length, r.round); break;
        case JournalRecord::kLabel: deserialize(payload, length, r.label); break;
        default: throw std::runtime_error("unknown record kind");
      }
    } catch (const std::exception& e) {
      throw std::runtime_error(surf::str("journal ", path, ": unreadable record at byte ", at, ": ", e.what()));
    }
    r.kind = static_cast<JournalRecord::Kind>(kind);
    if (records) records->push_back(std::move(r));
    at += 9 + length;
  }
  return at;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace

std::vector<JournalRecord> LearnerJournal::read(const std::string& path, std::string* warning) {
  std::vector<JournalRecord> records;
  if (!std::filesystem::exists(path)) return records;
  const std::string bytes = slurp(path);
  const size_t intact = parse(bytes, path, &records);
  if (intact != bytes.size() && warning)
    *warning = surf::str("journal ", path, ": dropped a torn last record (", bytes.size() - intact, " bytes)");
  return records;
}

LearnerJournal::LearnerJournal(const std::string& path) : path_(path) {
  if (std::filesystem::exists(path)) {
    const std::string bytes = slurp(path);
    const size_t intact = parse(bytes, path, nullptr);
    if (intact != bytes.size()) {
      // Usually half a record from a crash; but a damaged length field also looks like a torn tail, so the
      // cut-off bytes are kept next to the journal rather than destroyed.
      std::ofstream(surf::str(path, ".torn-at-", intact), std::ios::binary)
          .write(bytes.data() + intact, std::streamsize(bytes.size() - intact));
      std::filesystem::resize_file(path, intact);
    }
  }
  file_ = std::fopen(path.c_str(), "ab");
  if (!file_) throw std::runtime_error("cannot open the journal " + path + " for appending");
}

LearnerJournal::~LearnerJournal() {
  if (file_) std::fclose(file_);
}

void LearnerJournal::write(uint8_t kind, const std::vector<uint8_t>& payload) {
  const uint32_t length = static_cast<uint32_t>(payload.size());
  const uint32_t checksum = record_checksum(kind, payload.data(), payload.size());
  bool ok = std::fwrite(&kind, 1, 1, file_) == 1 && std::fwrite(&length, 4, 1, file_) == 1 &&
            (length == 0 || std::fwrite(payload.data(), length, 1, file_) == 1) &&
            std::fwrite(&checksum, 4, 1, file_) == 1;
  ok = ok && std::fflush(file_) == 0 && ::fsync(fileno(file_)) == 0;
  if (!ok) throw std::runtime_error("cannot write the journal " + path_ + " (disk full?)");
}

void LearnerJournal::append_run(const std::string& run_config) {
  write(JournalRecord::kRun, std::vector<uint8_t>(run_config.begin(), run_config.end()));
}
void LearnerJournal::append(const surf_msgs::AddTransitions::Request& t) {
  write(JournalRecord::kTransitions, serialize(t));
}
void LearnerJournal::append(const surf_msgs::RunFeedbackRound::Request& r) { write(JournalRecord::kRound, serialize(r)); }
void LearnerJournal::append(const surf_msgs::PreferenceLabel& l) { write(JournalRecord::kLabel, serialize(l)); }

}  // namespace surf_reward
