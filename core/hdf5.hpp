#pragma once
/// A small checked layer over the HDF5 C API for result and checkpoint files: every call's return value
/// is checked and a failure throws std::runtime_error naming the call and the object. Files are
/// written under a temporary name and renamed on close (see atomic_file.hpp).
#include <hdf5.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace st::core {

class Hdf5Writer {
 public:
  /// Creates `path` (through a temporary file, renamed by commit()).
  explicit Hdf5Writer(const std::string& path);
  /// Creates `path` as a copy of the closed HDF5 file `copy_of`, to be extended (through its own temporary
  /// file, renamed by commit(); `copy_of` may be `path` itself, which stays untouched until the commit).
  Hdf5Writer(const std::string& path, const std::string& copy_of);
  ~Hdf5Writer();
  Hdf5Writer(const Hdf5Writer&) = delete;
  Hdf5Writer& operator=(const Hdf5Writer&) = delete;

  /// Creates a group (and its parents), e.g. "/snapshots/000001".
  void group(const std::string& path);
  /// A dataset of doubles with shape `dims` (row major) and a "unit" attribute.
  void write(const std::string& path, const std::vector<double>& data, const std::vector<std::uint64_t>& dims,
             const std::string& unit = "");
  void write(const std::string& path, const std::vector<std::uint64_t>& data, const std::vector<std::uint64_t>& dims);
  void write(const std::string& path, const std::vector<std::int64_t>& data, const std::vector<std::uint64_t>& dims);
  void write_strings(const std::string& path, const std::vector<std::string>& data);
  /// A string attribute on an object (replaces one of the same name).
  void attribute(const std::string& object, const std::string& name, const std::string& value);
  /// Removes a dataset or group (and what it holds) if it exists.
  void remove(const std::string& path);
  /// Closes and renames into place.
  void commit();
  /// Writes `path` atomically as a complete copy of what this file holds so far, extended by what `add`
  /// writes into the copy; this file stays open and unchanged. A periodic checkpoint of a file that grows.
  void commit_copy(const std::string& path, const std::function<void(Hdf5Writer&)>& add);

 private:
  Hdf5Writer(const std::string& path, const std::string& copy_of, const std::string& tmp);
  std::string m_path, m_tmp;
  hid_t m_file = -1;
};

class Hdf5Reader {
 public:
  explicit Hdf5Reader(const std::string& path);
  ~Hdf5Reader();
  Hdf5Reader(const Hdf5Reader&) = delete;
  Hdf5Reader& operator=(const Hdf5Reader&) = delete;
  bool exists(const std::string& path) const;
  /// The names of a group's members, in name order.
  std::vector<std::string> children(const std::string& group) const;
  /// A string attribute of an object ("" if it has none of that name).
  std::string attribute(const std::string& object, const std::string& name) const;
  std::vector<double> doubles(const std::string& path) const;
  std::vector<std::uint64_t> u64(const std::string& path) const;
  std::vector<std::int64_t> i64(const std::string& path) const;
  std::vector<std::string> strings(const std::string& path) const;

 private:
  std::string m_path;
  hid_t m_file = -1;
};

}  // namespace st::core
