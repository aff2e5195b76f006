#include "h5_io.h"

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include "surf/common/check.h"

namespace surf_reward::h5 {
namespace {

using surf::str;

// HDF5 prints its error stack to stderr by default; every failure here becomes one exception instead.
void quiet_errors() {
  static const bool done = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)done;
}

Handle string_type() {
  Handle t(H5Tcopy(H5T_C_S1));
  H5Tset_size(t.get(), H5T_VARIABLE);
  H5Tset_cset(t.get(), H5T_CSET_UTF8);
  return t;
}

std::string dims_text(const std::vector<hsize_t>& dims) {
  std::string s = "[";
  for (size_t i = 0; i < dims.size(); ++i) s += str(i ? ", " : "", dims[i]);
  return s + "]";
}

}  // namespace

Handle& Handle::operator=(Handle&& o) noexcept {
  if (this != &o) {
    Handle old(id_);
    id_ = o.id_;
    o.id_ = -1;
  }
  return *this;
}

Handle::~Handle() {
  if (id_ < 0) return;
  switch (H5Iget_type(id_)) {
    case H5I_FILE: H5Fclose(id_); break;
    case H5I_GROUP: H5Gclose(id_); break;
    case H5I_DATASET: H5Dclose(id_); break;
    case H5I_DATASPACE: H5Sclose(id_); break;
    case H5I_DATATYPE: H5Tclose(id_); break;
    case H5I_ATTR: H5Aclose(id_); break;
    case H5I_GENPROP_LST: H5Pclose(id_); break;
    default: break;
  }
}

template <> hid_t native_type<float>() { return H5T_NATIVE_FLOAT; }
template <> hid_t native_type<double>() { return H5T_NATIVE_DOUBLE; }
template <> hid_t native_type<uint8_t>() { return H5T_NATIVE_UINT8; }
template <> hid_t native_type<int8_t>() { return H5T_NATIVE_INT8; }
template <> hid_t native_type<int32_t>() { return H5T_NATIVE_INT32; }
template <> hid_t native_type<uint32_t>() { return H5T_NATIVE_UINT32; }
template <> hid_t native_type<int64_t>() { return H5T_NATIVE_INT64; }
template <> hid_t native_type<uint64_t>() { return H5T_NATIVE_UINT64; }

void Node::fail(const std::string& what) const { throw std::runtime_error(str(file_, ": ", what)); }

Node create_file(const std::string& path) {
  quiet_errors();
  Handle f(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
  if (!f.valid()) throw std::runtime_error(str("cannot create HDF5 file ", path));
  return Node(std::move(f), path, "/");
}

Node open_file(const std::string& path) {
  quiet_errors();
  if (!std::filesystem::exists(path)) throw std::runtime_error(str(path, ": no such file"));
  if (H5Fis_hdf5(path.c_str()) <= 0) throw std::runtime_error(str(path, ": not an HDF5 file"));
  Handle f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
  if (!f.valid()) throw std::runtime_error(str(path, ": cannot open (damaged or truncated HDF5 file?)"));
  return Node(std::move(f), path, "/");
}

Node Node::create_group(const std::string& name) const {
  Handle g(H5Gcreate2(id(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  if (!g.valid()) fail(str("cannot create group ", child_path(name)));
  return Node(std::move(g), file_, child_path(name));
}

void Node::attribute(const std::string& name, const std::string& value) const {
  Handle type = string_type(), space(H5Screate(H5S_SCALAR));
  Handle a(H5Acreate2(id(), name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT));
  const char* p = value.c_str();
  if (!a.valid() || H5Awrite(a.get(), type.get(), &p) < 0) fail(str("cannot write attribute ", path_, "@", name));
}

template <typename T>
static void scalar_attribute(const Node& n, const std::string& name, T value) {
  Handle space(H5Screate(H5S_SCALAR));
  Handle a(H5Acreate2(n.id(), name.c_str(), native_type<T>(), space.get(), H5P_DEFAULT, H5P_DEFAULT));
  if (!a.valid() || H5Awrite(a.get(), native_type<T>(), &value) < 0)
    n.fail(str("cannot write attribute ", n.path(), "@", name));
}
void Node::attribute(const std::string& name, int64_t value) const { scalar_attribute(*this, name, value); }
void Node::attribute(const std::string& name, double value) const { scalar_attribute(*this, name, value); }

template <typename T>
void Node::dataset(const std::string& name, const std::vector<hsize_t>& dims, const std::vector<T>& data) const {
  hsize_t n = 1;
  for (hsize_t d : dims) n *= d;
  if (n != data.size()) fail(str(child_path(name), ": ", data.size(), " values for shape ", dims_text(dims)));
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr));
  Handle properties(H5Pcreate(H5P_DATASET_CREATE));
  if (n >= 4096) {  // compress the big arrays (episodes); h5py and every HDF5 build read deflate
    std::vector<hsize_t> chunk = dims;
    chunk[0] = std::min<hsize_t>(dims[0], 1024);
    H5Pset_chunk(properties.get(), static_cast<int>(chunk.size()), chunk.data());
    H5Pset_shuffle(properties.get());
    H5Pset_deflate(properties.get(), 4);
  }
  Handle d(H5Dcreate2(id(), name.c_str(), native_type<T>(), space.get(), H5P_DEFAULT, properties.get(),
                      H5P_DEFAULT));
  if (!d.valid()) fail(str("cannot create dataset ", child_path(name)));
  if (n > 0 && H5Dwrite(d.get(), native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
    fail(str("cannot write dataset ", child_path(name)));
}

void Node::strings(const std::string& name, const std::vector<std::string>& values) const {
  std::vector<const char*> p;
  for (const auto& v : values) p.push_back(v.c_str());
  const hsize_t n = values.size();
  Handle type = string_type(), space(H5Screate_simple(1, &n, nullptr));
  Handle d(H5Dcreate2(id(), name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  if (!d.valid()) fail(str("cannot create dataset ", child_path(name)));
  if (n > 0 && H5Dwrite(d.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data()) < 0)
    fail(str("cannot write dataset ", child_path(name)));
}

bool Node::has(const std::string& name) const { return H5Lexists(id(), name.c_str(), H5P_DEFAULT) > 0; }

Node Node::group(const std::string& name) const {
  if (!has(name)) fail(str("missing group ", child_path(name)));
  Handle g(H5Gopen2(id(), name.c_str(), H5P_DEFAULT));
  if (!g.valid()) fail(str(child_path(name), " is not a group"));
  return Node(std::move(g), file_, child_path(name));
}

std::vector<std::string> Node::children() const {
  H5G_info_t info;
  if (H5Gget_info(id(), &info) < 0) fail(str("cannot list ", path_));
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t size = H5Lget_name_by_idx(id(), ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    std::string name(size_t(std::max<ssize_t>(size, 0)), '\0');
    H5Lget_name_by_idx(id(), ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), name.size() + 1, H5P_DEFAULT);
    names.push_back(name);
  }
  return names;
}

bool Node::has_attribute(const std::string& name) const { return H5Aexists(id(), name.c_str()) > 0; }

std::string Node::string_attribute(const std::string& name) const {
  if (!has_attribute(name)) fail(str("missing attribute ", path_, "@", name));
  Handle a(H5Aopen(id(), name.c_str(), H5P_DEFAULT)), type(H5Aget_type(a.get()));
  if (H5Tget_class(type.get()) != H5T_STRING) fail(str("attribute ", path_, "@", name, " is not a string"));
  if (H5Tis_variable_str(type.get()) > 0) {
    Handle memory = string_type();
    char* p = nullptr;
    if (H5Aread(a.get(), memory.get(), &p) < 0 || !p) fail(str("cannot read attribute ", path_, "@", name));
    std::string value(p);
    H5free_memory(p);
    return value;
  }
  std::string value(H5Tget_size(type.get()), '\0');  // a fixed-length string (e.g. written by other tools)
  if (H5Aread(a.get(), type.get(), value.data()) < 0) fail(str("cannot read attribute ", path_, "@", name));
  return value.substr(0, value.find('\0'));
}

int64_t Node::int_attribute(const std::string& name) const {
  if (!has_attribute(name)) fail(str("missing attribute ", path_, "@", name));
  Handle a(H5Aopen(id(), name.c_str(), H5P_DEFAULT)), type(H5Aget_type(a.get()));
  if (H5Tget_class(type.get()) != H5T_INTEGER) fail(str("attribute ", path_, "@", name, " is not an integer"));
  int64_t value = 0;
  if (H5Aread(a.get(), H5T_NATIVE_INT64, &value) < 0) fail(str("cannot read attribute ", path_, "@", name));
  return value;
}

std::vector<hsize_t> Node::shape(const std::string& name) const {
  if (!has(name)) fail(str("missing dataset ", child_path(name)));
  Handle d(H5Dopen2(id(), name.c_str(), H5P_DEFAULT));
  if (!d.valid()) fail(str(child_path(name), " is not a dataset"));
  Handle space(H5Dget_space(d.get()));
  std::vector<hsize_t> dims(size_t(std::max(0, H5Sget_simple_extent_ndims(space.get()))));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return dims;
}

template <typename T>
std::vector<T> Node::read(const std::string& name, const std::vector<hsize_t>& expected) const {
  const std::vector<hsize_t> dims = shape(name);
  bool ok = dims.size() == expected.size();
  for (size_t i = 0; ok && i < dims.size(); ++i) ok = expected[i] == kAny || expected[i] == dims[i];
  if (!ok) {
    std::string want = "[";
    for (size_t i = 0; i < expected.size(); ++i)
      want += str(i ? ", " : "", expected[i] == kAny ? std::string("*") : std::to_string(expected[i]));
    fail(str(child_path(name), " has shape ", dims_text(dims), ", expected ", want, "]"));
  }
  hsize_t n = 1;
  for (hsize_t d : dims) n *= d;
  std::vector<T> out(n);
  Handle d(H5Dopen2(id(), name.c_str(), H5P_DEFAULT)), type(H5Dget_type(d.get()));
  const H5T_class_t kind = H5Tget_class(type.get());
  if (kind != H5T_INTEGER && kind != H5T_FLOAT) fail(str(child_path(name), " is not numeric"));
  if (n > 0 && H5Dread(d.get(), native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    fail(str("cannot read dataset ", child_path(name)));
  return out;
}

std::vector<std::string> Node::read_strings(const std::string& name, hsize_t expected) const {
  const std::vector<hsize_t> dims = shape(name);
  if (dims.size() != 1 || dims[0] != expected)
    fail(str(child_path(name), " has shape ", dims_text(dims), ", expected [", expected, "]"));
  Handle d(H5Dopen2(id(), name.c_str(), H5P_DEFAULT)), type(H5Dget_type(d.get()));
  if (H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) <= 0)
    fail(str(child_path(name), " is not a variable-length string dataset"));
  std::vector<char*> p(expected, nullptr);
  Handle memory = string_type(), space(H5Dget_space(d.get()));
  std::vector<std::string> out;
  if (expected == 0) return out;
  if (H5Dread(d.get(), memory.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data()) < 0)
    fail(str("cannot read dataset ", child_path(name)));
  for (char* s : p) out.emplace_back(s ? s : "");
  H5Dvlen_reclaim(memory.get(), space.get(), H5P_DEFAULT, p.data());
  return out;
}

#define SURF_H5_INSTANTIATE(T)                                                                              \
  template void Node::dataset<T>(const std::string&, const std::vector<hsize_t>&, const std::vector<T>&) const; \
  template std::vector<T> Node::read<T>(const std::string&, const std::vector<hsize_t>&) const;
SURF_H5_INSTANTIATE(float)
SURF_H5_INSTANTIATE(double)
SURF_H5_INSTANTIATE(uint8_t)
SURF_H5_INSTANTIATE(int8_t)
SURF_H5_INSTANTIATE(int32_t)
SURF_H5_INSTANTIATE(uint32_t)
SURF_H5_INSTANTIATE(int64_t)
SURF_H5_INSTANTIATE(uint64_t)
#undef SURF_H5_INSTANTIATE

}  // namespace surf_reward::h5
