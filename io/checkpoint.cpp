/// @file checkpoint.cpp
/// HDF5 checkpoints (see checkpoint.hpp).

#include "io/checkpoint.hpp"

#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include <hdf5.h>

namespace gbm::io {

namespace {

// 2: the protocols' state by field name ("protocol.state.<field>"), written by the protocol
// runner; 1 kept it as unnamed vectors read back by index.
constexpr const char* kFormat = "gbm-checkpoint-2";

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::runtime_error("checkpoint " + path + ": " + what);
}

template <class T>
hid_t type_of() {
  if constexpr (std::is_same_v<T, double>) return H5T_NATIVE_DOUBLE;
  if constexpr (std::is_same_v<T, std::int64_t>) return H5T_NATIVE_INT64;
  if constexpr (std::is_same_v<T, std::uint32_t>) return H5T_NATIVE_UINT32;
  if constexpr (std::is_same_v<T, std::uint8_t>) return H5T_NATIVE_UINT8;
}

/// Writes one column into group `g` (an empty column as a dataset of size 0).
template <class T>
void write_column(hid_t g, const std::string& path, const std::string& name,
                  const std::vector<T>& v) {
  const hsize_t n = v.size();
  const hid_t space = H5Screate_simple(1, &n, nullptr);
  const hid_t d =
      H5Dcreate2(g, name.c_str(), type_of<T>(), space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  const herr_t rc =
      d < 0 ? -1 : (n ? H5Dwrite(d, type_of<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) : 0);
  if (d >= 0) H5Dclose(d);
  H5Sclose(space);
  if (d < 0 || rc < 0) fail(path, "cannot write " + name);
}

template <class T>
void write_group(hid_t f, const std::string& path, const char* group,
                 const std::map<std::string, std::vector<T>>& columns,
                 const std::map<std::string, std::vector<T>>* more) {
  const hid_t g = H5Gcreate2(f, group, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (g < 0) fail(path, std::string("cannot create group ") + group);
  for (const auto& [name, v] : columns) write_column(g, path, name, v);
  if (more) {
    for (const auto& [name, v] : *more) {
      if (!columns.count(name)) write_column(g, path, name, v);
    }
  }
  H5Gclose(g);
}

template <class T>
void read_group(hid_t f, const std::string& path, const char* group,
                std::map<std::string, std::vector<T>>& out) {
  const hid_t g = H5Gopen2(f, group, H5P_DEFAULT);
  if (g < 0) fail(path, std::string("no group ") + group);
  H5G_info_t info{};
  H5Gget_info(g, &info);
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    char name[1024];
    const ssize_t len =
        H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, i, name, sizeof name, H5P_DEFAULT);
    if (len < 0 || static_cast<std::size_t>(len) >= sizeof name) fail(path, "bad dataset name");
    const hid_t d = H5Dopen2(g, name, H5P_DEFAULT);
    if (d < 0) fail(path, std::string("cannot open ") + name);
    const hid_t space = H5Dget_space(d);
    const hssize_t n = H5Sget_simple_extent_npoints(space);
    std::vector<T> v(static_cast<std::size_t>(std::max<hssize_t>(n, 0)));
    const herr_t rc =
        v.empty() ? 0 : H5Dread(d, type_of<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    H5Sclose(space);
    H5Dclose(d);
    if (rc < 0) fail(path, std::string("cannot read ") + name);
    out[name] = std::move(v);
  }
  H5Gclose(g);
}

}  // namespace

void write_checkpoint(const std::string& path, const StateBag& state, const StateBag* extra) {
  const std::string tmp = path + ".tmp";
  const hid_t f = H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (f < 0) fail(path, "cannot create " + tmp);
  try {
    std::map<std::string, std::vector<std::uint8_t>> text;
    for (const StateBag* b : {&state, extra}) {
      if (!b) continue;
      for (const auto& [k, v] : b->text) text[k] = std::vector<std::uint8_t>(v.begin(), v.end());
    }
    text["format"] =
        std::vector<std::uint8_t>(kFormat, kFormat + std::char_traits<char>::length(kFormat));
    write_group(f, path, "f64", state.f64, extra ? &extra->f64 : nullptr);
    write_group(f, path, "i64", state.i64, extra ? &extra->i64 : nullptr);
    write_group(f, path, "u32", state.u32, extra ? &extra->u32 : nullptr);
    write_group(f, path, "u8", state.u8, extra ? &extra->u8 : nullptr);
    write_group<std::uint8_t>(f, path, "text", text, nullptr);
  } catch (...) {
    H5Fclose(f);
    std::remove(tmp.c_str());
    throw;
  }
  if (H5Fclose(f) < 0) fail(path, "cannot close " + tmp);
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) fail(path, "cannot rename " + tmp + ": " + ec.message());
}

StateBag read_checkpoint(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) fail(path, "no such file");
  // Our own message, not HDF5's error stack, for a file that is not a checkpoint.
  H5E_auto2_t handler = nullptr;
  void* data = nullptr;
  H5Eget_auto2(H5E_DEFAULT, &handler, &data);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  H5Eset_auto2(H5E_DEFAULT, handler, data);
  if (f < 0) fail(path, "not an HDF5 file");
  StateBag b;
  try {
    std::map<std::string, std::vector<std::uint8_t>> text;
    read_group(f, path, "text", text);
    const auto it = text.find("format");
    if (it == text.end()) fail(path, std::string("no format: not a checkpoint of ") + kFormat);
    const std::string format(it->second.begin(), it->second.end());
    if (format != kFormat)
      fail(path, "written in format " + format + "; this build reads " + kFormat +
                     " only: run the scene again from its start");
    text.erase(it);
    for (const auto& [k, v] : text) b.text[k] = std::string(v.begin(), v.end());
    read_group(f, path, "f64", b.f64);
    read_group(f, path, "i64", b.i64);
    read_group(f, path, "u32", b.u32);
    read_group(f, path, "u8", b.u8);
  } catch (...) {
    H5Fclose(f);
    throw;
  }
  H5Fclose(f);
  return b;
}

}  // namespace gbm::io
