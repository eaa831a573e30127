#include "core/hdf5.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "core/atomic_file.hpp"

namespace st::core {

namespace {
void check(herr_t r, const char* call, const std::string& what) {
  if (r < 0) throw std::runtime_error(fmt::format("HDF5: {} failed for '{}'", call, what));
}
/// HDF5 prints its own error stack (about 30 lines) for every failed call; every call here is checked and a
/// failure becomes one exception naming the call and the file, so the automatic printing is turned off.
void quiet_hdf5() {
  static const bool quiet = [] { return H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr) >= 0; }();
  (void)quiet;
}

hid_t check_id(hid_t id, const char* call, const std::string& what) {
  if (id < 0) throw std::runtime_error(fmt::format("HDF5: {} failed for '{}'", call, what));
  return id;
}
template <class T>
void write_any(hid_t file, const std::string& path, const std::vector<T>& data, const std::vector<std::uint64_t>& dims,
               hid_t file_type, hid_t mem_type) {
  std::vector<hsize_t> d(dims.begin(), dims.end());
  std::uint64_t n = 1;
  for (auto x : dims) n *= x;
  if (n != data.size()) throw std::invalid_argument(fmt::format("HDF5: '{}' has {} values for its shape", path, data.size()));
  const hid_t space = check_id(H5Screate_simple(static_cast<int>(d.size()), d.data(), nullptr), "H5Screate_simple", path);
  const hid_t ds = H5Dcreate2(file, path.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (ds < 0) {
    H5Sclose(space);
    throw std::runtime_error("HDF5: H5Dcreate2 failed for '" + path + "'");
  }
  const herr_t w = data.empty() ? 0 : H5Dwrite(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data());
  H5Dclose(ds);
  H5Sclose(space);
  check(w, "H5Dwrite", path);
}
template <class T>
std::vector<T> read_any(hid_t file, const std::string& path, hid_t mem_type) {
  const hid_t ds = check_id(H5Dopen2(file, path.c_str(), H5P_DEFAULT), "H5Dopen2", path);
  const hid_t space = H5Dget_space(ds);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  std::vector<T> out(static_cast<std::size_t>(std::max<hssize_t>(n, 0)));
  const herr_t r = out.empty() ? 0 : H5Dread(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data());
  H5Sclose(space);
  H5Dclose(ds);
  check(r, "H5Dread", path);
  return out;
}
}  // namespace

Hdf5Writer::Hdf5Writer(const std::string& path) : m_path(path), m_tmp(temporary_path_for(path)) {
  quiet_hdf5();
  const auto parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  m_file = check_id(H5Fcreate(m_tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), "H5Fcreate", m_tmp);
}

Hdf5Writer::Hdf5Writer(const std::string& path, const std::string& copy_of)
    : Hdf5Writer(path, copy_of, temporary_path_for(path)) {}

Hdf5Writer::Hdf5Writer(const std::string& path, const std::string& copy_of, const std::string& tmp) : m_path(path), m_tmp(tmp) {
  quiet_hdf5();
  if (!std::filesystem::is_regular_file(copy_of)) throw std::runtime_error("HDF5: '" + copy_of + "' is not a readable file");
  if (H5Fis_hdf5(copy_of.c_str()) <= 0) throw std::runtime_error("HDF5: '" + copy_of + "' is not an HDF5 file (H5Fis_hdf5)");
  std::error_code ec;
  std::filesystem::copy_file(copy_of, m_tmp, std::filesystem::copy_options::overwrite_existing, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot copy '{}' to '{}': {}", copy_of, m_tmp, ec.message()));
  const hid_t f = H5Fopen(m_tmp.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (f < 0) {
    std::filesystem::remove(m_tmp, ec);
    throw std::runtime_error("HDF5: H5Fopen failed for '" + m_tmp + "' (a copy of '" + copy_of + "')");
  }
  m_file = f;
}

Hdf5Writer::~Hdf5Writer() {
  if (m_file >= 0) {
    H5Fclose(m_file);
    std::error_code ec;
    std::filesystem::remove(m_tmp, ec);  // not committed: leave nothing behind
  }
}

void Hdf5Writer::group(const std::string& path) {
  std::string sofar;
  std::stringstream ss(path);
  std::string part;
  while (std::getline(ss, part, '/')) {
    if (part.empty()) continue;
    sofar += "/" + part;
    if (H5Lexists(m_file, sofar.c_str(), H5P_DEFAULT) > 0) continue;
    const hid_t g = check_id(H5Gcreate2(m_file, sofar.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "H5Gcreate2", sofar);
    H5Gclose(g);
  }
}

void Hdf5Writer::write(const std::string& path, const std::vector<double>& data, const std::vector<std::uint64_t>& dims,
                       const std::string& unit) {
  write_any(m_file, path, data, dims, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE);
  if (!unit.empty()) attribute(path, "unit", unit);
}

void Hdf5Writer::write(const std::string& path, const std::vector<std::uint64_t>& data, const std::vector<std::uint64_t>& dims) {
  write_any(m_file, path, data, dims, H5T_STD_U64LE, H5T_NATIVE_UINT64);
}

void Hdf5Writer::write(const std::string& path, const std::vector<std::int64_t>& data, const std::vector<std::uint64_t>& dims) {
  write_any(m_file, path, data, dims, H5T_STD_I64LE, H5T_NATIVE_INT64);
}

void Hdf5Writer::write_strings(const std::string& path, const std::vector<std::string>& data) {
  std::vector<const char*> ptrs;
  for (const auto& s : data) ptrs.push_back(s.c_str());
  hsize_t n = data.size();
  const hid_t space = check_id(H5Screate_simple(1, &n, nullptr), "H5Screate_simple", path);
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, H5T_VARIABLE);
  const hid_t ds = H5Dcreate2(m_file, path.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  herr_t w = ds < 0 ? -1 : (ptrs.empty() ? 0 : H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, ptrs.data()));
  if (ds >= 0) H5Dclose(ds);
  H5Tclose(type);
  H5Sclose(space);
  check(w, "H5Dcreate2/H5Dwrite", path);
}

void Hdf5Writer::attribute(const std::string& object, const std::string& name, const std::string& value) {
  const hid_t obj = check_id(H5Oopen(m_file, object.c_str(), H5P_DEFAULT), "H5Oopen", object);
  if (H5Aexists(obj, name.c_str()) > 0 && H5Adelete(obj, name.c_str()) < 0) {
    H5Oclose(obj);
    throw std::runtime_error("HDF5: H5Adelete failed for '" + object + "@" + name + "'");
  }
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, value.size() + 1);
  const hid_t attr = H5Acreate2(obj, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT);
  const herr_t w = attr < 0 ? -1 : H5Awrite(attr, type, value.c_str());
  if (attr >= 0) H5Aclose(attr);
  H5Tclose(type);
  H5Sclose(space);
  H5Oclose(obj);
  check(w, "H5Acreate2/H5Awrite", object + "@" + name);
}

void Hdf5Writer::remove(const std::string& path) {
  if (H5Lexists(m_file, path.c_str(), H5P_DEFAULT) <= 0) return;
  check(H5Ldelete(m_file, path.c_str(), H5P_DEFAULT), "H5Ldelete", path);
}

void Hdf5Writer::commit_copy(const std::string& path, const std::function<void(Hdf5Writer&)>& add) {
  // closed, the file is complete on disk and can be copied; reopened before anything can throw past here
  check(H5Fclose(m_file), "H5Fclose", m_tmp);
  m_file = -1;
  std::exception_ptr failure;
  try {
    Hdf5Writer copy(path, m_tmp, temporary_path_for(path) + ".copy");
    add(copy);
    copy.commit();
  } catch (...) {
    failure = std::current_exception();
  }
  m_file = check_id(H5Fopen(m_tmp.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), "H5Fopen", m_tmp);
  if (failure) std::rethrow_exception(failure);
}

void Hdf5Writer::commit() {
  check(H5Fclose(m_file), "H5Fclose", m_tmp);
  m_file = -1;
  rename_into_place(m_tmp, m_path);
}

Hdf5Reader::Hdf5Reader(const std::string& path) : m_path(path) {
  quiet_hdf5();
  if (!std::filesystem::is_regular_file(path)) throw std::runtime_error("HDF5: '" + path + "' is not a readable file");
  if (H5Fis_hdf5(path.c_str()) <= 0) throw std::runtime_error("HDF5: '" + path + "' is not an HDF5 file (H5Fis_hdf5)");
  m_file = check_id(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "H5Fopen", path);
}

Hdf5Reader::~Hdf5Reader() {
  if (m_file >= 0) H5Fclose(m_file);
}

bool Hdf5Reader::exists(const std::string& path) const { return H5Lexists(m_file, path.c_str(), H5P_DEFAULT) > 0; }

std::vector<std::string> Hdf5Reader::children(const std::string& group) const {
  const hid_t g = check_id(H5Gopen2(m_file, group.c_str(), H5P_DEFAULT), "H5Gopen2", group);
  H5G_info_t info;
  const herr_t r = H5Gget_info(g, &info);
  std::vector<std::string> out;
  for (hsize_t i = 0; r >= 0 && i < info.nlinks; ++i) {
    const ssize_t n = H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (n < 0) break;
    std::string name(static_cast<std::size_t>(n) + 1, '\0');
    H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), name.size(), H5P_DEFAULT);
    name.resize(static_cast<std::size_t>(n));
    out.push_back(name);
  }
  H5Gclose(g);
  check(r, "H5Gget_info", group);
  if (out.size() != info.nlinks) throw std::runtime_error("HDF5: H5Lget_name_by_idx failed for '" + group + "'");
  return out;
}

std::string Hdf5Reader::attribute(const std::string& object, const std::string& name) const {
  const hid_t obj = check_id(H5Oopen(m_file, object.c_str(), H5P_DEFAULT), "H5Oopen", object);
  if (H5Aexists(obj, name.c_str()) <= 0) {
    H5Oclose(obj);
    return "";
  }
  const hid_t attr = H5Aopen(obj, name.c_str(), H5P_DEFAULT);
  const hid_t type = attr < 0 ? -1 : H5Aget_type(attr);
  const std::size_t size = type < 0 ? 0 : H5Tget_size(type);
  std::string value(size, '\0');
  const herr_t r = (type < 0 || H5Tis_variable_str(type) > 0) ? -1 : H5Aread(attr, type, value.data());
  if (type >= 0) H5Tclose(type);
  if (attr >= 0) H5Aclose(attr);
  H5Oclose(obj);
  check(r, "H5Aread", object + "@" + name);
  value.resize(value.find('\0') == std::string::npos ? value.size() : value.find('\0'));
  return value;
}

std::vector<double> Hdf5Reader::doubles(const std::string& p) const { return read_any<double>(m_file, p, H5T_NATIVE_DOUBLE); }
std::vector<std::uint64_t> Hdf5Reader::u64(const std::string& p) const { return read_any<std::uint64_t>(m_file, p, H5T_NATIVE_UINT64); }
std::vector<std::int64_t> Hdf5Reader::i64(const std::string& p) const { return read_any<std::int64_t>(m_file, p, H5T_NATIVE_INT64); }

std::vector<std::string> Hdf5Reader::strings(const std::string& path) const {
  const hid_t ds = check_id(H5Dopen2(m_file, path.c_str(), H5P_DEFAULT), "H5Dopen2", path);
  const hid_t space = H5Dget_space(ds);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, H5T_VARIABLE);
  std::vector<char*> buf(static_cast<std::size_t>(std::max<hssize_t>(n, 0)), nullptr);
  const herr_t r = buf.empty() ? 0 : H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data());
  std::vector<std::string> out;
  for (char* c : buf) out.emplace_back(c ? c : "");
  if (!buf.empty() && r >= 0) H5Dvlen_reclaim(type, space, H5P_DEFAULT, buf.data());
  H5Tclose(type);
  H5Sclose(space);
  H5Dclose(ds);
  check(r, "H5Dread", path);
  return out;
}

}  // namespace st::core
