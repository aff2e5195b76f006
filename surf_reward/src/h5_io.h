// A thin layer over the HDF5 C API: owned handles, typed datasets and attributes, and errors as
// std::runtime_error naming the file and the object path (HDF5's own error stack printing is turned off).
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

namespace surf_reward::h5 {

// An HDF5 identifier closed with the matching H5*close when the handle goes.
class Handle {
 public:
  Handle() = default;
  explicit Handle(hid_t id) : id_(id) {}
  Handle(Handle&& o) noexcept : id_(o.id_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle();
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }

 private:
  hid_t id_ = -1;
};

// The element types the dataset layout uses.
template <typename T>
hid_t native_type();

// A file or group and the names to report errors with.
class Node {
 public:
  Node(Handle handle, std::string file, std::string path)
      : handle_(std::move(handle)), file_(std::move(file)), path_(std::move(path)) {}
  hid_t id() const { return handle_.get(); }
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  std::string child_path(const std::string& name) const { return path_ == "/" ? "/" + name : path_ + "/" + name; }
  [[noreturn]] void fail(const std::string& what) const;

  // Writing.
  Node create_group(const std::string& name) const;
  void attribute(const std::string& name, const std::string& value) const;
  void attribute(const std::string& name, int64_t value) const;
  void attribute(const std::string& name, double value) const;
  // A dataset of `dims` (1 or 2 dimensions, row-major); data.size() must be their product.
  template <typename T>
  void dataset(const std::string& name, const std::vector<hsize_t>& dims, const std::vector<T>& data) const;
  void strings(const std::string& name, const std::vector<std::string>& values) const;  // UTF-8, 1-D

  // Reading; every missing object or wrong type is an error naming it.
  bool has(const std::string& name) const;
  Node group(const std::string& name) const;
  std::vector<std::string> children() const;  // names, in HDF5's (alphabetical) order
  bool has_attribute(const std::string& name) const;
  std::string string_attribute(const std::string& name) const;
  int64_t int_attribute(const std::string& name) const;
  std::vector<hsize_t> shape(const std::string& name) const;  // of a dataset
  // The dataset's values; its rank and, where `expected` is not kAny, each dimension must match.
  template <typename T>
  std::vector<T> read(const std::string& name, const std::vector<hsize_t>& expected) const;
  std::vector<std::string> read_strings(const std::string& name, hsize_t expected) const;

  static constexpr hsize_t kAny = ~hsize_t(0);

 private:
  Handle handle_;
  std::string file_, path_;
};

// A new file (truncating) / an existing one, read-only. Errors name the file.
Node create_file(const std::string& path);
Node open_file(const std::string& path);

}  // namespace surf_reward::h5
