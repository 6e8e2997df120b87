#pragma once
// Helpers shared by the tests of io/'s HDF5 and XDMF writers: a temporary folder, reading text
// files and string attributes, and picking XDMF attributes apart.

#include <hdf5.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include <catch2/catch.hpp>

namespace gbm::test {

/// A fresh directory under the system temporary directory, removed at the end of the test.
struct TempDir {
  std::filesystem::path path;
  explicit TempDir(const std::string& prefix) {
    std::random_device rd;
    path = std::filesystem::temp_directory_path() /
           (prefix + std::to_string(rd()) + std::to_string(rd()));
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A fixed-length string attribute of an HDF5 object.
inline std::string read_string_attribute(hid_t object, const char* name) {
  INFO("attribute " << name);
  const hid_t attr = H5Aopen(object, name, H5P_DEFAULT);
  REQUIRE(attr >= 0);
  const hid_t type = H5Aget_type(attr);
  REQUIRE(H5Tget_class(type) == H5T_STRING);
  REQUIRE(H5Tis_variable_str(type) == 0);
  std::string text(H5Tget_size(type), '\0');
  REQUIRE(H5Aread(attr, type, text.data()) >= 0);
  H5Tclose(type);
  H5Aclose(attr);
  return std::string(text.c_str());
}

/// The value of attribute `name` in the inside of an XML tag ("" when absent).
inline std::string xml_attribute(const std::string& tag, const std::string& name) {
  const std::string key = " " + name + "=\"";
  const auto at = tag.find(key);
  if (at == std::string::npos) return "";
  const auto first = at + key.size();
  return tag.substr(first, tag.find('"', first) - first);
}

/// The numbers of an XDMF Dimensions attribute.
inline std::vector<hsize_t> parse_dims(const std::string& text) {
  std::istringstream in(text);
  std::vector<hsize_t> dims;
  for (hsize_t d; in >> d;) dims.push_back(d);
  return dims;
}

}  // namespace gbm::test
