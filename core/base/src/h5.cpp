#include "drilos/base/h5.hpp"

#include <hdf5.h>

#include <cstring>

#include "drilos/base/atomic_file.hpp"
#include "drilos/base/error.hpp"

namespace drilos::h5 {
namespace {

// Silences HDF5's own error printing (drilos reports errors itself). The library is
// thread-safe, and its automatic error printing is a per-thread setting: every thread that
// touches a file (the sweep's workers) turns it off for itself. Before the library starts,
// its exit handler is switched off: after a failed close (a full disk) HDF5's own cleanup at
// exit dereferences the half-closed file and crashes; every drilos file is closed by its
// h5::File, so the handler has nothing left to do.
void quiet() {
  static const bool once = [] {
    H5dont_atexit();
    return true;
  }();
  (void)once;
  thread_local const bool quiet_here = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)quiet_here;
}

struct Handle {  // closes any hid_t with the given closer
  hid_t id;
  herr_t (*closer)(hid_t);
  ~Handle() {
    if (id >= 0) closer(id);
  }
};

template <class T> hid_t mem_type();
template <> hid_t mem_type<double>() { return H5T_NATIVE_DOUBLE; }
template <> hid_t mem_type<float>() { return H5T_NATIVE_FLOAT; }
template <> hid_t mem_type<std::int32_t>() { return H5T_NATIVE_INT32; }
template <> hid_t mem_type<std::int64_t>() { return H5T_NATIVE_INT64; }
template <> hid_t mem_type<std::uint8_t>() { return H5T_NATIVE_UINT8; }
template <> hid_t mem_type<std::uint64_t>() { return H5T_NATIVE_UINT64; }

// A temporary of an AtomicFile (FINAL.tmp.PID) is reported under its final name: the
// temporary is removed when the error unwinds, the final name is what the user asked for.
// (A temporary of a temporary, FINAL.tmp.PID.tmp.PID, is FINAL too.)
std::string display_name(std::string file) {
  for (;;) {
    const auto k = file.rfind(".tmp.");
    if (k == std::string::npos || k + 5 == file.size()) return file;
    for (std::size_t i = k + 5; i < file.size(); ++i)
      if (file[i] < '0' || file[i] > '9') return file;
    file.resize(k);
  }
}

[[noreturn]] void h5fail(const std::string& file, const std::string& what, const std::string& why) {
  fail(display_name(file), what, why, "");
}

// Creation property lists without object time stamps: the same content gives the same bytes.
hid_t untimed_plist(hid_t cls) {
  const hid_t p = H5Pcreate(cls);
  H5Pset_obj_track_times(p, 0);
  return p;
}

bool link_exists(hid_t file, const std::string& name) {
  // Check every level so that a missing parent does not raise an HDF5 error.
  if (name.empty() || name == "/") return true;
  std::string path;
  std::size_t start = name[0] == '/' ? 1 : 0;
  while (start <= name.size()) {
    const std::size_t end = name.find('/', start);
    path.push_back('/');
    path.append(name, start, end == std::string::npos ? std::string::npos : end - start);
    if (H5Lexists(file, path.c_str(), H5P_DEFAULT) <= 0) return false;
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return true;
}

void make_parents(hid_t file, const std::string& name, const std::string& fname) {
  const std::size_t slash = name.rfind('/');
  if (slash == std::string::npos || slash == 0) return;
  const std::string parent = name.substr(0, slash);
  if (link_exists(file, parent)) return;
  Handle lcpl{H5Pcreate(H5P_LINK_CREATE), H5Pclose};
  H5Pset_create_intermediate_group(lcpl.id, 1);
  Handle gcpl{untimed_plist(H5P_GROUP_CREATE), H5Pclose};
  Handle g{H5Gcreate2(file, parent.c_str(), lcpl.id, gcpl.id, H5P_DEFAULT), H5Gclose};
  if (g.id < 0) h5fail(fname, "group '" + parent + "'", "cannot create");
}

Handle open_object(hid_t file, const std::string& object, const std::string& fname) {
  if (!link_exists(file, object)) h5fail(fname, "'" + object + "'", "missing object");
  Handle o{H5Oopen(file, object.c_str(), H5P_DEFAULT), H5Oclose};
  if (o.id < 0) h5fail(fname, "'" + object + "'", "cannot open");
  return o;
}

Handle open_attr_for_write(hid_t obj, const std::string& key, hid_t type) {
  if (H5Aexists(obj, key.c_str()) > 0) H5Adelete(obj, key.c_str());
  Handle space{H5Screate(H5S_SCALAR), H5Sclose};
  return Handle{H5Acreate2(obj, key.c_str(), type, space.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
}

}  // namespace

File File::create(const std::filesystem::path& path) {
  quiet();
  Handle fcpl{untimed_plist(H5P_FILE_CREATE), H5Pclose};
  const hid_t id = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl.id, H5P_DEFAULT);
  if (id < 0) h5fail(path.string(), "", "cannot create HDF5 file (a full disk, a read-only folder?)");
  return File(id, path.string(), true);
}

File File::open(const std::filesystem::path& path) {
  quiet();
  if (!std::filesystem::exists(path)) h5fail(path.string(), "", "no such file");
  const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id < 0) h5fail(path.string(), "", "not a readable HDF5 file");
  return File(id, path.string());
}

File File::open_rw(const std::filesystem::path& path) {
  quiet();
  const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (id < 0) h5fail(path.string(), "", "cannot open HDF5 file for writing");
  return File(id, path.string(), true);
}

File::File(File&& other) noexcept
    : id_(other.id_), path_(std::move(other.path_)), writable_(other.writable_) {
  other.id_ = -1;
}
File& File::operator=(File&& other) noexcept {
  if (this != &other) {
    close_noexcept();
    id_ = other.id_;
    path_ = std::move(other.path_);
    writable_ = other.writable_;
    other.id_ = -1;
  }
  return *this;
}
File::~File() { close_noexcept(); }

// H5Fclose writes what the library still caches (metadata, the superblock): on a full disk
// or an I/O error it is where a write fails, so its status is checked, never dropped.
bool File::close_id() {
  if (id_ < 0) return true;
  quiet();
  const hid_t id = id_;
  id_ = -1;
  return H5Fclose(id) >= 0;
}

void File::close() {
  if (!close_id() && writable_)
    h5fail(path_, "", "a failed close: the file is incomplete (is the disk full?)");
}

void File::close_noexcept() noexcept {
  if (!close_id() && writable_)
    note_write_failure(path_, "the HDF5 close failed");
}

void File::create_group(const std::string& name) {
  if (link_exists(id_, name)) return;
  Handle lcpl{H5Pcreate(H5P_LINK_CREATE), H5Pclose};
  H5Pset_create_intermediate_group(lcpl.id, 1);
  Handle gcpl{untimed_plist(H5P_GROUP_CREATE), H5Pclose};
  Handle g{H5Gcreate2(id_, name.c_str(), lcpl.id, gcpl.id, H5P_DEFAULT), H5Gclose};
  if (g.id < 0) h5fail(path_, "group '" + name + "'", "cannot create");
}

bool File::exists(const std::string& name) const { return link_exists(id_, name); }

template <class T>
void File::write(const std::string& name, const T* data, const Shape& shape, const std::string& unit) {
  make_parents(id_, name, path_);
  if (link_exists(id_, name)) H5Ldelete(id_, name.c_str(), H5P_DEFAULT);
  std::vector<hsize_t> dims(shape.begin(), shape.end());
  Handle space{H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose};
  Handle dcpl{untimed_plist(H5P_DATASET_CREATE), H5Pclose};
  Handle ds{H5Dcreate2(id_, name.c_str(), mem_type<T>(), space.id, H5P_DEFAULT, dcpl.id, H5P_DEFAULT),
            H5Dclose};
  if (ds.id < 0) h5fail(path_, "dataset '" + name + "'", "cannot create");
  std::size_t n = 1;
  for (auto d : shape) n *= d;
  if (n > 0 && H5Dwrite(ds.id, mem_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    h5fail(path_, "dataset '" + name + "'", "write failed");
  if (!unit.empty()) set_attr(name, "unit", unit);
}

Shape File::shape(const std::string& name) const {
  if (!link_exists(id_, name)) h5fail(path_, "dataset '" + name + "'", "missing dataset");
  Handle ds{H5Dopen2(id_, name.c_str(), H5P_DEFAULT), H5Dclose};
  if (ds.id < 0) h5fail(path_, "dataset '" + name + "'", "not a dataset");
  Handle space{H5Dget_space(ds.id), H5Sclose};
  const int rank = H5Sget_simple_extent_ndims(space.id);
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank > 0 ? rank : 0));
  if (rank > 0) H5Sget_simple_extent_dims(space.id, dims.data(), nullptr);
  return Shape(dims.begin(), dims.end());
}

template <class T>
std::vector<T> File::read(const std::string& name, Shape* out_shape) const {
  const Shape s = shape(name);
  std::size_t n = 1;
  for (auto d : s) n *= d;
  Handle ds{H5Dopen2(id_, name.c_str(), H5P_DEFAULT), H5Dclose};
  Handle ftype{H5Dget_type(ds.id), H5Tclose};
  const H5T_class_t cls = H5Tget_class(ftype.id);
  if (cls != H5T_INTEGER && cls != H5T_FLOAT)
    h5fail(path_, "dataset '" + name + "'", "non-numeric type");
  std::vector<T> out(n);
  if (n > 0 && H5Dread(ds.id, mem_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    h5fail(path_, "dataset '" + name + "'", "read failed");
  if (out_shape) *out_shape = s;
  return out;
}

#define DRILOS_H5_INSTANTIATE(T)                                                            \
  template void File::write<T>(const std::string&, const T*, const Shape&, const std::string&); \
  template std::vector<T> File::read<T>(const std::string&, Shape*) const;
DRILOS_H5_INSTANTIATE(double)
DRILOS_H5_INSTANTIATE(float)
DRILOS_H5_INSTANTIATE(std::int32_t)
DRILOS_H5_INSTANTIATE(std::int64_t)
DRILOS_H5_INSTANTIATE(std::uint8_t)
DRILOS_H5_INSTANTIATE(std::uint64_t)
#undef DRILOS_H5_INSTANTIATE

void File::write_strings(const std::string& name, const std::vector<std::string>& values) {
  make_parents(id_, name, path_);
  if (link_exists(id_, name)) H5Ldelete(id_, name.c_str(), H5P_DEFAULT);
  Handle type{H5Tcopy(H5T_C_S1), H5Tclose};
  H5Tset_size(type.id, H5T_VARIABLE);
  H5Tset_cset(type.id, H5T_CSET_UTF8);
  hsize_t n = values.size();
  Handle space{H5Screate_simple(1, &n, nullptr), H5Sclose};
  Handle dcpl{untimed_plist(H5P_DATASET_CREATE), H5Pclose};
  Handle ds{H5Dcreate2(id_, name.c_str(), type.id, space.id, H5P_DEFAULT, dcpl.id, H5P_DEFAULT),
            H5Dclose};
  if (ds.id < 0) h5fail(path_, "dataset '" + name + "'", "cannot create");
  std::vector<const char*> ptrs;
  for (const auto& v : values) ptrs.push_back(v.c_str());
  if (n > 0 && H5Dwrite(ds.id, type.id, H5S_ALL, H5S_ALL, H5P_DEFAULT, ptrs.data()) < 0)
    h5fail(path_, "dataset '" + name + "'", "write failed");
}

std::vector<std::string> File::read_strings(const std::string& name) const {
  const Shape s = shape(name);
  if (s.size() != 1) h5fail(path_, "dataset '" + name + "'", "expected a 1-D string dataset");
  Handle ds{H5Dopen2(id_, name.c_str(), H5P_DEFAULT), H5Dclose};
  Handle ftype{H5Dget_type(ds.id), H5Tclose};
  if (H5Tget_class(ftype.id) != H5T_STRING)
    h5fail(path_, "dataset '" + name + "'", "expected strings");
  Handle type{H5Tcopy(H5T_C_S1), H5Tclose};
  H5Tset_size(type.id, H5T_VARIABLE);
  H5Tset_cset(type.id, H5Tget_cset(ftype.id));
  std::vector<char*> ptrs(s[0], nullptr);
  if (!ptrs.empty() && H5Dread(ds.id, type.id, H5S_ALL, H5S_ALL, H5P_DEFAULT, ptrs.data()) < 0)
    h5fail(path_, "dataset '" + name + "'", "read failed");
  std::vector<std::string> out;
  for (char* p : ptrs) out.emplace_back(p ? p : "");
  Handle space{H5Dget_space(ds.id), H5Sclose};
  if (!ptrs.empty()) H5Dvlen_reclaim(type.id, space.id, H5P_DEFAULT, ptrs.data());
  return out;
}

void File::set_attr(const std::string& object, const std::string& key, const std::string& value) {
  Handle o = open_object(id_, object, path_);
  Handle type{H5Tcopy(H5T_C_S1), H5Tclose};
  H5Tset_size(type.id, value.empty() ? 1 : value.size());
  H5Tset_cset(type.id, H5T_CSET_UTF8);
  Handle a = open_attr_for_write(o.id, key, type.id);
  if (a.id < 0 || H5Awrite(a.id, type.id, value.empty() ? "" : value.data()) < 0)
    h5fail(path_, "attribute '" + object + "@" + key + "'", "write failed");
}

void File::set_attr(const std::string& object, const std::string& key, double value) {
  Handle o = open_object(id_, object, path_);
  Handle a = open_attr_for_write(o.id, key, H5T_NATIVE_DOUBLE);
  if (a.id < 0 || H5Awrite(a.id, H5T_NATIVE_DOUBLE, &value) < 0)
    h5fail(path_, "attribute '" + object + "@" + key + "'", "write failed");
}

void File::set_attr(const std::string& object, const std::string& key, std::int64_t value) {
  Handle o = open_object(id_, object, path_);
  Handle a = open_attr_for_write(o.id, key, H5T_NATIVE_INT64);
  if (a.id < 0 || H5Awrite(a.id, H5T_NATIVE_INT64, &value) < 0)
    h5fail(path_, "attribute '" + object + "@" + key + "'", "write failed");
}

bool File::has_attr(const std::string& object, const std::string& key) const {
  if (!link_exists(id_, object)) return false;
  Handle o = open_object(id_, object, path_);
  return H5Aexists(o.id, key.c_str()) > 0;
}

std::string File::attr_string(const std::string& object, const std::string& key) const {
  if (!has_attr(object, key)) h5fail(path_, "attribute '" + object + "@" + key + "'", "missing attribute");
  Handle o = open_object(id_, object, path_);
  Handle a{H5Aopen(o.id, key.c_str(), H5P_DEFAULT), H5Aclose};
  Handle type{H5Aget_type(a.id), H5Tclose};
  if (H5Tget_class(type.id) != H5T_STRING)
    h5fail(path_, "attribute '" + object + "@" + key + "'", "expected a string");
  if (H5Tis_variable_str(type.id) > 0) {
    char* p = nullptr;
    Handle mt{H5Tcopy(H5T_C_S1), H5Tclose};
    H5Tset_size(mt.id, H5T_VARIABLE);
    H5Aread(a.id, mt.id, &p);
    std::string s = p ? p : "";
    H5free_memory(p);
    return s;
  }
  const std::size_t n = H5Tget_size(type.id);
  std::string s(n, '\0');
  H5Aread(a.id, type.id, s.data());
  s.resize(std::strlen(s.c_str()));
  return s;
}

double File::attr_double(const std::string& object, const std::string& key) const {
  if (!has_attr(object, key)) h5fail(path_, "attribute '" + object + "@" + key + "'", "missing attribute");
  Handle o = open_object(id_, object, path_);
  Handle a{H5Aopen(o.id, key.c_str(), H5P_DEFAULT), H5Aclose};
  double v = 0;
  if (H5Aread(a.id, H5T_NATIVE_DOUBLE, &v) < 0)
    h5fail(path_, "attribute '" + object + "@" + key + "'", "expected a number");
  return v;
}

std::int64_t File::attr_int(const std::string& object, const std::string& key) const {
  if (!has_attr(object, key)) h5fail(path_, "attribute '" + object + "@" + key + "'", "missing attribute");
  Handle o = open_object(id_, object, path_);
  Handle a{H5Aopen(o.id, key.c_str(), H5P_DEFAULT), H5Aclose};
  std::int64_t v = 0;
  if (H5Aread(a.id, H5T_NATIVE_INT64, &v) < 0)
    h5fail(path_, "attribute '" + object + "@" + key + "'", "expected an integer");
  return v;
}

}  // namespace drilos::h5
