#pragma once
/// @file state.hpp
/// A run's state as named columns, for checkpoints: what the model, the solver, the creep
/// integrator and a protocol write to continue later bit for bit. Pure data: io/checkpoint.hpp
/// writes it to HDF5 and reads it back.
///
/// Every value is a column of one of four types (a scalar is a column of one); names are dotted
/// paths ("model.points.x", "solver.time"). Reading a missing name, or one of another type or
/// length, throws std::runtime_error naming it: a checkpoint of another build or scene is refused
/// rather than half loaded.

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace gbm {

struct StateBag {
  std::map<std::string, std::vector<double>> f64;
  std::map<std::string, std::vector<std::int64_t>> i64;
  std::map<std::string, std::vector<std::uint32_t>> u32;
  std::map<std::string, std::vector<std::uint8_t>> u8;
  std::map<std::string, std::string> text;

  void put(const std::string& k, const std::vector<double>& v) { f64[k] = v; }
  void put(const std::string& k, const std::vector<std::int64_t>& v) { i64[k] = v; }
  void put(const std::string& k, const std::vector<std::uint32_t>& v) { u32[k] = v; }
  void put(const std::string& k, const std::vector<std::uint8_t>& v) { u8[k] = v; }
  void put_scalar(const std::string& k, double v) { f64[k] = {v}; }
  void put_int(const std::string& k, std::int64_t v) { i64[k] = {v}; }
  void put_text(const std::string& k, const std::string& v) { text[k] = v; }

  /// The column `k` into `out`; when `size` is not SIZE_MAX its length must be `size`.
  template <class T>
  void get(const std::string& k, std::vector<T>& out, std::size_t size = SIZE_MAX) const {
    const auto& m = table<T>();
    const auto it = m.find(k);
    if (it == m.end()) throw std::runtime_error("checkpoint: no column " + k);
    if (size != SIZE_MAX && it->second.size() != size)
      throw std::runtime_error("checkpoint: column " + k + " has " +
                               std::to_string(it->second.size()) + " values, expected " +
                               std::to_string(size));
    out = it->second;
  }
  double scalar(const std::string& k) const {
    std::vector<double> v;
    get(k, v, 1);
    return v[0];
  }
  std::int64_t integer(const std::string& k) const {
    std::vector<std::int64_t> v;
    get(k, v, 1);
    return v[0];
  }
  const std::string& string(const std::string& k) const {
    const auto it = text.find(k);
    if (it == text.end()) throw std::runtime_error("checkpoint: no text " + k);
    return it->second;
  }

 private:
  template <class T>
  const std::map<std::string, std::vector<T>>& table() const {
    if constexpr (std::is_same_v<T, double>) return f64;
    if constexpr (std::is_same_v<T, std::int64_t>) return i64;
    if constexpr (std::is_same_v<T, std::uint32_t>) return u32;
    if constexpr (std::is_same_v<T, std::uint8_t>) return u8;
  }
};

}  // namespace gbm
