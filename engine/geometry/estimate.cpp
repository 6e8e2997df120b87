/// @file estimate.cpp
/// Size and memory estimates of a specimen before it is built.

#include "engine/geometry/estimate.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include <fmt/format.h>

#include "engine/core/diagnostics.hpp"

namespace gbm::geometry {

namespace {

constexpr double fan_zones_per_grain = 34.0;
constexpr double refined_zones_per_edge_volume = 63.6;
constexpr double bytes_per_zone = 2.4e3;
constexpr double bytes_per_grain = 6.2e3;

std::string gib(double bytes) {
  return fmt::format("{:.3g} GiB", bytes / 1073741824.0);
}

}  // namespace

SizeEstimate estimate_size(const SpecimenSpec& spec) {
  SizeEstimate e;
  const DomainSpec& d = spec.domain;
  double smallest = 0, largest = 0;
  if (d.kind == DomainKind::cylinder) {
    e.volume = std::numbers::pi * 0.25 * d.diameter * d.diameter * d.height;
    smallest = std::min(d.diameter, d.height);
    largest = std::max(d.diameter, d.height);
  } else if (d.kind == DomainKind::box) {
    e.volume = d.box_size.prod();
    smallest = d.box_size.minCoeff();
    largest = d.box_size.maxCoeff();
  } else {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo;
    for (const auto& p : d.polyhedra) {
      for (const auto& v : p.vertices) {
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
      }
    }
    if (!d.polyhedra.empty()) {
      const Eigen::Vector3d size = hi - lo;
      e.volume = size.prod();
      smallest = size.minCoeff();
      largest = size.maxCoeff();
    }
  }
  e.aspect = smallest > 0 ? largest / smallest : 0.0;
  // The cells: with sub-grains, subgrains per grain (a cell of a two-scale tessellation has
  // about a grain's zones).
  const double grains = d.kind == DomainKind::polyhedra
                            ? static_cast<double>(d.polyhedra.size())
                            : static_cast<double>(spec.grains.count) * spec.grains.subgrains;
  e.zones = fan_zones_per_grain * grains;
  if (spec.zoning.mode == ZoningMode::refined && spec.zoning.max_edge > 0) {
    const double h = spec.zoning.max_edge;
    e.zones = std::max(e.zones, refined_zones_per_edge_volume * e.volume / (h * h * h));
  }
  e.bytes = bytes_per_zone * e.zones + bytes_per_grain * grains;
  return e;
}

void check_size(const SpecimenSpec& spec, double available_bytes, const std::string& source) {
  const SizeEstimate e = estimate_size(spec);
  std::vector<Diagnostic> problems;
  const bool cylinder = spec.domain.kind == DomainKind::cylinder;
  if (e.aspect > max_domain_aspect) {
    problems.push_back(Diagnostic{
        source, 0, 0, cylinder ? "specimen.height" : "specimen.size",
        cylinder ? fmt::format("{:g} m (diameter {:g} m)", spec.domain.height, spec.domain.diameter)
                 : fmt::format("aspect {:.3g}", e.aspect),
        "length (m)", fmt::format("a largest extent <= {:g} x the smallest", max_domain_aspect),
        fmt::format("the specimen is {:.3g} times longer than it is wide: no tessellation can "
                    "zone grains in it",
                    e.aspect)});
  }
  const bool refined = spec.zoning.mode == ZoningMode::refined;
  const std::string key = refined ? "zoning.max_edge" : "grains.count";
  const std::string value =
      refined ? fmt::format("{:g} m", spec.zoning.max_edge) : fmt::format("{}", spec.grains.count);
  if (e.zones > 4294967295.0) {
    problems.push_back(Diagnostic{source, 0, 0, key, value, refined ? "length (m)" : "",
                                  "fewer than 2^32 zones",
                                  fmt::format("the specimen would need about {:.3g} zones; zone "
                                              "ids are 32-bit",
                                              e.zones)});
  } else if (available_bytes > 0 && e.bytes > available_bytes) {
    problems.push_back(Diagnostic{
        source, 0, 0, key, value, refined ? "length (m)" : "",
        fmt::format("a specimen that fits in this machine's {}", gib(available_bytes)),
        fmt::format("the run would need about {} for about {:.3g} zones; {}", gib(e.bytes), e.zones,
                    refined ? "raise max_edge" : "use fewer grains")});
  }
  if (!problems.empty()) throw InputError(std::move(problems));
}

double physical_memory() {
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long size = sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || size <= 0) return 0.0;
  return static_cast<double>(pages) * static_cast<double>(size);
}

}  // namespace gbm::geometry
