#pragma once
// A small RAII layer over the HDF5 C API: one file, datasets of numbers or strings,
// attributes for units and provenance. Every failure throws drilos::Error naming the file
// and the dataset or attribute. HDF5 types stay inside h5.cpp.
//
//   auto f = h5::File::create(tmp_path);
//   f.write("particles/radius", radius, {n}, "m");        // unit stored as attribute "unit"
//   f.set_attr("/", "seed", std::int64_t{42});
//   auto r = h5::File::open(path).read<double>("particles/radius");
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace drilos::h5 {

using Shape = std::vector<std::size_t>;

class File {
 public:
  static File create(const std::filesystem::path& path);   // truncates
  static File open(const std::filesystem::path& path);     // read-only
  static File open_rw(const std::filesystem::path& path);  // read-write
  File(File&& other) noexcept;
  File& operator=(File&& other) noexcept;
  File(const File&) = delete;
  File& operator=(const File&) = delete;
  ~File();

  const std::string& path() const { return path_; }
  // Closes the file; for a file opened for writing, a failed close (a full disk: the
  // library writes its cached metadata here) throws drilos::Error naming the file. The
  // destructor closes too, and reports such a failure through note_write_failure, so that
  // an AtomicFile around the file refuses to commit it.
  void close();

  // Groups: "a/b/c" creates each missing level; no-op when present.
  void create_group(const std::string& name);
  bool exists(const std::string& name) const;  // group or dataset, any depth

  // Numeric datasets, row-major; shape {n} or {rows, cols} (any rank).
  // T: double, float, int32_t, int64_t, uint8_t, uint64_t. Parent groups are created.
  // Overwrites an existing dataset of the same name.
  template <class T>
  void write(const std::string& name, const T* data, const Shape& shape,
             const std::string& unit = "");
  template <class T>
  void write(const std::string& name, std::span<const T> data, const std::string& unit = "") {
    write<T>(name, data.data(), Shape{data.size()}, unit);
  }
  template <class T>
  void write(const std::string& name, const std::vector<T>& data, const std::string& unit = "") {
    write<T>(name, data.data(), Shape{data.size()}, unit);
  }
  // Reads the whole dataset converted to T; `shape` receives its dimensions.
  template <class T>
  std::vector<T> read(const std::string& name, Shape* shape = nullptr) const;
  Shape shape(const std::string& name) const;

  void write_strings(const std::string& name, const std::vector<std::string>& values);
  std::vector<std::string> read_strings(const std::string& name) const;

  // Attributes on a group or dataset ("/" is the root group).
  void set_attr(const std::string& object, const std::string& key, const std::string& value);
  void set_attr(const std::string& object, const std::string& key, const char* value) {
    set_attr(object, key, std::string(value));
  }
  void set_attr(const std::string& object, const std::string& key, double value);
  void set_attr(const std::string& object, const std::string& key, std::int64_t value);
  bool has_attr(const std::string& object, const std::string& key) const;
  std::string attr_string(const std::string& object, const std::string& key) const;
  double attr_double(const std::string& object, const std::string& key) const;
  std::int64_t attr_int(const std::string& object, const std::string& key) const;

 private:
  File(std::int64_t id, std::string path, bool writable = false)
      : id_(id), path_(std::move(path)), writable_(writable) {}
  bool close_id();                // false when H5Fclose failed
  void close_noexcept() noexcept;  // a failed close of a written file: note_write_failure
  std::int64_t id_ = -1;  // hid_t
  std::string path_;
  bool writable_ = false;
};

}  // namespace drilos::h5
