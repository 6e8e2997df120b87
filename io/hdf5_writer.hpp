#pragma once
/// @file hdf5_writer.hpp
/// Internal to io/: the checked HDF5 writing helpers that geometry_writer.cpp and results.cpp
/// share (an owning handle, a writer that names its file in every error, quiet error printing),
/// and the temporary-file helpers. Not installed and not included outside io/: HDF5 stays in io.

#include <hdf5.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include <fmt/format.h>

namespace gbm::io::detail {

namespace fs = std::filesystem;

/// Switches off HDF5's automatic error printing for its lifetime and restores it afterwards.
class QuietHdf5 {
 public:
  QuietHdf5() {
    // Without the previous handler there is nothing to restore, so printing stays as it was.
    saved_ = H5Eget_auto2(H5E_DEFAULT, &func_, &data_) >= 0 &&
             H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr) >= 0;
  }
  ~QuietHdf5() {
    if (saved_) H5Eset_auto2(H5E_DEFAULT, func_, data_);
  }
  QuietHdf5(const QuietHdf5&) = delete;
  QuietHdf5& operator=(const QuietHdf5&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
  bool saved_ = false;
};

/// Owns one HDF5 identifier and closes it with the matching H5?close.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() { reset(); }
  Handle(Handle&& other) noexcept : id_(std::exchange(other.id_, -1)), close_(other.close_) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle& operator=(Handle&& other) noexcept {
    if (this != &other) {
      reset();
      id_ = std::exchange(other.id_, -1);
      close_ = other.close_;
    }
    return *this;
  }

  hid_t get() const { return id_; }
  /// Closes now and reports whether closing succeeded.
  bool reset() {
    bool ok = true;
    if (id_ >= 0) ok = close_(id_) >= 0;
    id_ = -1;
    return ok;
  }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

/// Writes into one HDF5 file and names the file in every error.
class H5Writer {
 public:
  explicit H5Writer(std::string path) : path_(std::move(path)) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error(fmt::format("cannot write {}: {}", path_, what));
  }
  hid_t check(hid_t id, const std::string& what) const {
    if (id < 0) fail(what);
    return id;
  }
  void check_status(herr_t status, const std::string& what) const {
    if (status < 0) fail(what);
  }

  /// A fixed-length, null-terminated UTF-8 string type holding `text`.
  Handle string_type(const std::string& text) const {
    Handle type(check(H5Tcopy(H5T_C_S1), "H5Tcopy"), H5Tclose);
    check_status(H5Tset_size(type.get(), text.size() + 1), "H5Tset_size");
    check_status(H5Tset_strpad(type.get(), H5T_STR_NULLTERM), "H5Tset_strpad");
    check_status(H5Tset_cset(type.get(), H5T_CSET_UTF8), "H5Tset_cset");
    return type;
  }

  /// Writes the scalar attribute `name` on object `where`.
  void scalar_attribute(hid_t where, const std::string& name, hid_t memory_type, hid_t file_type,
                        const void* value) const {
    Handle space(check(H5Screate(H5S_SCALAR), "H5Screate"), H5Sclose);
    Handle attr(
        check(H5Acreate2(where, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
              "creating attribute " + name),
        H5Aclose);
    check_status(H5Awrite(attr.get(), memory_type, value), "writing attribute " + name);
    if (!attr.reset() || !space.reset()) fail("closing attribute " + name);
  }

  /// Writes the string attribute `name` = `text` on object `where`.
  void string_attribute(hid_t where, const std::string& name, const std::string& text) const {
    Handle type = string_type(text);
    scalar_attribute(where, name, type.get(), type.get(), text.c_str());
    if (!type.reset()) fail("closing the type of attribute " + name);
  }

  /// Creates group `name` under `where`.
  Handle group(hid_t where, const std::string& name) const {
    return Handle(check(H5Gcreate2(where, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                        "creating group " + name),
                  H5Gclose);
  }

  /// Writes dataset `name` (rows x columns; columns 0 means one-dimensional) with attribute `unit`.
  void dataset(hid_t where, const std::string& name, const void* data, std::size_t rows,
               std::size_t columns, hid_t memory_type, hid_t file_type,
               const std::string& unit) const {
    const std::array<hsize_t, 2> dims{static_cast<hsize_t>(rows), static_cast<hsize_t>(columns)};
    Handle space(check(H5Screate_simple(columns == 0 ? 1 : 2, dims.data(), nullptr),
                       "creating the dataspace of " + name),
                 H5Sclose);
    Handle set(check(H5Dcreate2(where, name.c_str(), file_type, space.get(), H5P_DEFAULT,
                                H5P_DEFAULT, H5P_DEFAULT),
                     "creating dataset " + name),
               H5Dclose);
    // A zero-length dataset has nothing to write (and HDF5 rejects a null buffer).
    if (rows > 0) {
      check_status(H5Dwrite(set.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data),
                   "writing dataset " + name);
    }
    string_attribute(set.get(), "unit", unit);
    if (!set.reset() || !space.reset()) fail("closing dataset " + name);
  }

  /// Creates the empty, chunked (`chunk` entries), extendible 1-D dataset `name` with attribute
  /// `unit`.
  Handle extendible(hid_t where, const std::string& name, hid_t file_type, const std::string& unit,
                    hsize_t chunk = 1024) const {
    const hsize_t dims = 0;
    const hsize_t max_dims = H5S_UNLIMITED;
    Handle space(check(H5Screate_simple(1, &dims, &max_dims), "creating the dataspace of " + name),
                 H5Sclose);
    Handle plist(check(H5Pcreate(H5P_DATASET_CREATE), "H5Pcreate"), H5Pclose);
    check_status(H5Pset_chunk(plist.get(), 1, &chunk), "setting the chunks of " + name);
    Handle set(check(H5Dcreate2(where, name.c_str(), file_type, space.get(), H5P_DEFAULT,
                                plist.get(), H5P_DEFAULT),
                     "creating dataset " + name),
               H5Dclose);
    string_attribute(set.get(), "unit", unit);
    if (!plist.reset() || !space.reset()) fail("closing the dataspace of " + name);
    return set;
  }

  /// Extends the 1-D dataset `set` (now `old_size` long) by `count` entries taken from `data`.
  void extend(hid_t set, const std::string& name, hsize_t old_size, hsize_t count,
              hid_t memory_type, const void* data) const {
    if (count == 0) return;
    const hsize_t new_size = old_size + count;
    check_status(H5Dset_extent(set, &new_size), "extending dataset " + name);
    Handle file_space(check(H5Dget_space(set), "getting the dataspace of " + name), H5Sclose);
    check_status(
        H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, &old_size, nullptr, &count, nullptr),
        "selecting the new entries of " + name);
    Handle memory_space(check(H5Screate_simple(1, &count, nullptr), "H5Screate_simple"), H5Sclose);
    check_status(
        H5Dwrite(set, memory_type, memory_space.get(), file_space.get(), H5P_DEFAULT, data),
        "writing dataset " + name);
    if (!memory_space.reset() || !file_space.reset()) fail("closing the dataspaces of " + name);
  }

  void f64(hid_t where, const std::string& name, const std::vector<double>& v, std::size_t columns,
           const std::string& unit) const {
    const std::size_t width = columns == 0 ? 1 : columns;
    dataset(where, name, v.data(), v.size() / width, columns, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE,
            unit);
  }
  void u32(hid_t where, const std::string& name, const std::vector<std::uint32_t>& v,
           std::size_t columns = 0) const {
    const std::size_t width = columns == 0 ? 1 : columns;
    dataset(where, name, v.data(), v.size() / width, columns, H5T_NATIVE_UINT32, H5T_STD_U32LE,
            "1");
  }
  void i32(hid_t where, const std::string& name, const std::vector<std::int32_t>& v) const {
    dataset(where, name, v.data(), v.size(), 0, H5T_NATIVE_INT32, H5T_STD_I32LE, "1");
  }
  void u8(hid_t where, const std::string& name, const std::vector<std::uint8_t>& v) const {
    dataset(where, name, v.data(), v.size(), 0, H5T_NATIVE_UINT8, H5T_STD_U8LE, "1");
  }

  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

inline void remove_quietly(const fs::path& p) {
  std::error_code ec;
  fs::remove(p, ec);
}

inline void rename_or_throw(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::rename(from, to, ec);
  if (ec) {
    remove_quietly(from);
    throw std::runtime_error(fmt::format("cannot write {}: renaming {} failed: {}", to.string(),
                                         from.string(), ec.message()));
  }
}
}  // namespace gbm::io::detail
