/// @file laguerre.cpp
/// Laguerre cells from CGAL's regular triangulation, clipped to a convex domain; seed generation
/// and morphology optimisation.
///
/// The optimisation (our own, in the spirit of Neper's): target equivalent diameters are sampled
/// from the log-normal target and scaled so their spheres fill the domain; seeds start from a
/// random sequential packing of spheres of those diameters (largest first) with weights equal to
/// their radii. Each iteration computes the cells, then
///   - moves each weight so the cell's volume approaches its target: a cell grows by dV when all
///   its
///     faces move out by dV / A, which a change of the squared radius of about 4 r_eq dV / A gives;
///   - when the mean sphericity is below target, moves seeds part of the way to their cell
///   centroids
///     (Lloyd steps make cells rounder).
/// The iteration with the smallest sum of the two Kolmogorov-Smirnov distances is kept.

#include "engine/geometry/laguerre.hpp"
#include "engine/core/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <thread>
#include <unordered_map>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Regular_triangulation_3.h>
#include <CGAL/Regular_triangulation_cell_base_3.h>
#include <CGAL/Regular_triangulation_vertex_base_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include "engine/core/diagnostics.hpp"

namespace gbm::geometry {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase =
    CGAL::Triangulation_vertex_base_with_info_3<std::uint32_t, Kernel,
                                                CGAL::Regular_triangulation_vertex_base_3<Kernel>>;
using CellBase = CGAL::Regular_triangulation_cell_base_3<Kernel>;
using DataStructure = CGAL::Triangulation_data_structure_3<VertexBase, CellBase>;
using RegularTriangulation = CGAL::Regular_triangulation_3<Kernel, DataStructure>;
using WeightedPoint = Kernel::Weighted_point_3;

/// Deterministic uniform doubles in [0, 1) and normals, independent of the standard library's
/// distribution implementations.
class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double normal() {
    double u = uniform();
    while (u <= 0.0) u = uniform();
    const double v = uniform();
    return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * std::numbers::pi * v);
  }

 private:
  std::mt19937_64 engine_;
};

bool inside(const ConvexDomain& domain, const Eigen::Vector3d& p, double margin) {
  for (const auto& plane : domain.planes) {
    if (plane.normal.dot(p) - plane.offset > -margin) return false;
  }
  return true;
}

Eigen::Vector3d random_point(const ConvexDomain& domain, Random& random, double margin) {
  for (int attempt = 0; attempt < 100000; ++attempt) {
    const Eigen::Vector3d p(domain.lo.x() + random.uniform() * (domain.hi.x() - domain.lo.x()),
                            domain.lo.y() + random.uniform() * (domain.hi.y() - domain.lo.y()),
                            domain.lo.z() + random.uniform() * (domain.hi.z() - domain.lo.z()));
    if (inside(domain, p, margin)) return p;
  }
  throw GeometryError("cannot place a seed inside the domain (is it degenerate?)");
}

/// Per-cell measures used by the optimisation.
struct CellMeasures {
  std::vector<double> volume, surface;
  std::vector<Eigen::Vector3d> centroid;
};

CellMeasures measure_cells(const std::vector<ConvexCell>& cells) {
  CellMeasures m;
  m.volume.resize(cells.size());
  m.surface.resize(cells.size());
  m.centroid.resize(cells.size());
  for_blocks(cells.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i)
      cells[i].measure(m.volume[i], m.surface[i], m.centroid[i]);
  });
  return m;
}

MorphologyStats stats_of(const CellMeasures& m, const MorphologySpec& target) {
  GrainGeometry g;
  for (std::size_t i = 0; i < m.volume.size(); ++i) {
    if (!(m.volume[i] > 0)) continue;
    const double d = std::cbrt(6.0 * m.volume[i] / std::numbers::pi);
    g.volume.push_back(m.volume[i]);
    g.diameq.push_back(d);
    g.sphericity.push_back(std::numbers::pi * d * d / m.surface[i]);
  }
  return morphology_stats(g, target);
}

std::atomic<int> requested_threads{0};

}  // namespace

void set_geometry_threads(int threads) {
  requested_threads = std::max(threads, 0);
}

int geometry_threads() {
  const int requested = requested_threads.load();
  if (requested > 0) return requested;
  return static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1u, 16u));
}

void for_blocks(std::size_t n, const std::function<void(std::size_t, std::size_t)>& body) {
  // One slice a worker, as even as the items allow, and none under 64 items.
  const std::size_t workers = std::min<std::size_t>(static_cast<std::size_t>(geometry_threads()),
                                                    std::max<std::size_t>(n / 64, 1));
  parallel::ThreadExecutor(static_cast<int>(workers)).run(workers, [&](std::size_t w) {
    body(n * w / workers, n * (w + 1) / workers);
  });
}

ConvexDomain make_convex_domain(const DomainSpec& spec) {
  ConvexDomain d;
  if (spec.kind == DomainKind::cylinder) {
    const double r = 0.5 * spec.diameter;
    const int n = spec.facets;
    d.planes.push_back({Eigen::Vector3d(0, 0, -1), 0.0, Boundary::bottom});
    d.planes.push_back({Eigen::Vector3d(0, 0, 1), spec.height, Boundary::top});
    const double apothem = r * std::cos(std::numbers::pi / n);
    for (int k = 0; k < n; ++k) {
      const double angle = 2.0 * std::numbers::pi * (k + 0.5) / n;
      d.planes.push_back(
          {Eigen::Vector3d(std::cos(angle), std::sin(angle), 0.0), apothem, Boundary::lateral});
    }
    d.lo = Eigen::Vector3d(-r, -r, 0.0);
    d.hi = Eigen::Vector3d(r, r, spec.height);
    d.volume = 0.5 * n * r * r * std::sin(2.0 * std::numbers::pi / n) * spec.height;
  } else if (spec.kind == DomainKind::box) {
    const Eigen::Vector3d h = 0.5 * spec.box_size;
    d.planes.push_back({Eigen::Vector3d(-1, 0, 0), h.x(), Boundary::x_min});
    d.planes.push_back({Eigen::Vector3d(1, 0, 0), h.x(), Boundary::x_max});
    d.planes.push_back({Eigen::Vector3d(0, -1, 0), h.y(), Boundary::y_min});
    d.planes.push_back({Eigen::Vector3d(0, 1, 0), h.y(), Boundary::y_max});
    d.planes.push_back({Eigen::Vector3d(0, 0, -1), 0.0, Boundary::bottom});
    d.planes.push_back({Eigen::Vector3d(0, 0, 1), spec.box_size.z(), Boundary::top});
    d.lo = Eigen::Vector3d(-h.x(), -h.y(), 0.0);
    d.hi = Eigen::Vector3d(h.x(), h.y(), spec.box_size.z());
    d.volume = spec.box_size.prod();
  } else {
    throw GeometryError("explicit polyhedra are not a convex domain for Laguerre cells");
  }
  d.length = (d.hi - d.lo).norm();
  return d;
}

std::vector<ConvexCell> laguerre_cells(const SeedSet& seeds, const ConvexDomain& domain,
                                       std::size_t* hidden) {
  const std::size_t n = seeds.position.size();
  std::vector<std::pair<WeightedPoint, std::uint32_t>> points;
  points.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = seeds.position[i];
    points.emplace_back(
        WeightedPoint(Kernel::Point_3(p.x(), p.y(), p.z()), seeds.radius[i] * seeds.radius[i]),
        static_cast<std::uint32_t>(i));
  }
  RegularTriangulation triangulation(points.begin(), points.end());

  // Power neighbours of every seed, ascending (independent of CGAL's internal order).
  std::vector<std::vector<std::uint32_t>> neighbours(n);
  std::vector<std::uint8_t> present(n, 0);
  for (auto v = triangulation.finite_vertices_begin(); v != triangulation.finite_vertices_end();
       ++v) {
    present[v->info()] = 1;
  }
  for (auto e = triangulation.finite_edges_begin(); e != triangulation.finite_edges_end(); ++e) {
    const std::uint32_t a = e->first->vertex(e->second)->info();
    const std::uint32_t b = e->first->vertex(e->third)->info();
    neighbours[a].push_back(b);
    neighbours[b].push_back(a);
  }
  if (hidden) *hidden = n - static_cast<std::size_t>(std::count(present.begin(), present.end(), 1));

  // Start from a box around the domain; faces of the box that do not lie on domain planes get the
  // bounding label and must be cut away by the domain planes.
  const Eigen::Vector3d pad = 0.05 * (domain.hi - domain.lo) + Eigen::Vector3d::Constant(1e-9);
  const Eigen::Vector3d lo = domain.lo - pad;
  const Eigen::Vector3d hi = domain.hi + pad;
  const std::int64_t labels[6] = {bounding_label, bounding_label, bounding_label,
                                  bounding_label, bounding_label, bounding_label};
  const ConvexCell start = ConvexCell::box(lo, hi, labels);
  const double tolerance = 1e-13 * domain.length;

  std::vector<ConvexCell> cells(n);
  for (auto& list : neighbours) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
  }
  for_blocks(n, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      if (!present[i]) continue;
      const auto& list = neighbours[i];
      ConvexCell cell = start;
      const Eigen::Vector3d& xi = seeds.position[i];
      const double wi = seeds.radius[i] * seeds.radius[i];
      for (std::uint32_t j : list) {
        const Eigen::Vector3d& xj = seeds.position[j];
        const double wj = seeds.radius[j] * seeds.radius[j];
        const Eigen::Vector3d delta = xj - xi;
        const double length = delta.norm();
        // |x - xi|^2 - wi <= |x - xj|^2 - wj, relative to xi: 2 (x - xi).delta <= |delta|^2 + wi -
        // wj.
        const double offset = (delta.squaredNorm() + (wi - wj)) / (2.0 * length);
        cell.clip(delta / length, offset + (delta / length).dot(xi), static_cast<std::int64_t>(j),
                  tolerance);
        if (cell.empty()) break;
      }
      for (std::size_t k = 0; k < domain.planes.size() && !cell.empty(); ++k) {
        cell.clip(domain.planes[k].normal, domain.planes[k].offset, domain_label(k), tolerance);
      }
      if (cell.empty()) cell = ConvexCell{};
      cells[i] = std::move(cell);
    }
  });
  return cells;
}

namespace {

/// Spreads the low 21 bits of v so that they occupy every third bit.
std::uint64_t spread_bits(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

}  // namespace

void order_along_curve(SeedSet& seeds, const ConvexDomain& domain) {
  const std::size_t n = seeds.position.size();
  const Eigen::Vector3d extent = (domain.hi - domain.lo).cwiseMax(1e-300);
  std::vector<std::pair<std::uint64_t, std::size_t>> keys(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d u = (seeds.position[i] - domain.lo).cwiseQuotient(extent);
    std::uint64_t key = 0;
    for (int d = 0; d < 3; ++d) {
      const double c = std::clamp(u[d], 0.0, 1.0) * double((1u << 21) - 1);
      key |= spread_bits(static_cast<std::uint64_t>(c)) << d;
    }
    keys[i] = {key, i};
  }
  std::stable_sort(keys.begin(), keys.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  SeedSet sorted;
  sorted.position.reserve(n);
  sorted.radius.reserve(n);
  for (const auto& [key, i] : keys) {
    sorted.position.push_back(seeds.position[i]);
    sorted.radius.push_back(seeds.radius[i]);
  }
  seeds = std::move(sorted);
}

SeedSet generate_seeds(const GrainSpec& spec, const ConvexDomain& domain,
                       TessellationReport* report) {
  const std::size_t n = static_cast<std::size_t>(spec.count);
  Random random(spec.seed);
  SeedSet seeds;
  seeds.position.reserve(n);
  seeds.radius.assign(n, 0.0);

  if (spec.method == SeedMethod::poisson) {
    for (std::size_t i = 0; i < n; ++i) seeds.position.push_back(random_point(domain, random, 0.0));
    if (report) report->iterations = 0;  // hidden seeds are counted by tessellate()
    return seeds;
  }

  // Target diameters: log-normal with the requested relative mean and sd, scaled to fill the
  // domain.
  const MorphologySpec& m = spec.morphology;
  const double sigma2 = std::log1p(m.diameq_sd * m.diameq_sd / (m.diameq_mean * m.diameq_mean));
  const double mu = std::log(m.diameq_mean) - 0.5 * sigma2;
  std::vector<double> diameter(n);
  double sum_cubes = 0.0;
  for (auto& d : diameter) {
    d = std::exp(mu + std::sqrt(sigma2) * random.normal());
    sum_cubes += d * d * d;
  }
  const double scale = std::cbrt(6.0 * domain.volume / (std::numbers::pi * sum_cubes));
  for (auto& d : diameter) d *= scale;
  std::sort(diameter.begin(), diameter.end(), std::greater<>());
  std::vector<double> target_volume(n);
  for (std::size_t i = 0; i < n; ++i)
    target_volume[i] = std::numbers::pi * std::pow(diameter[i], 3) / 6.0;

  // Random sequential packing of spheres of 0.8 x the target diameters, largest first.
  const double cell_size = 0.8 * diameter.front();
  auto cell_key = [&](const Eigen::Vector3d& p) {
    const auto ix = static_cast<std::int64_t>(std::floor((p.x() - domain.lo.x()) / cell_size));
    const auto iy = static_cast<std::int64_t>(std::floor((p.y() - domain.lo.y()) / cell_size));
    const auto iz = static_cast<std::int64_t>(std::floor((p.z() - domain.lo.z()) / cell_size));
    return std::array<std::int64_t, 3>{ix, iy, iz};
  };
  auto hash = [](std::int64_t x, std::int64_t y, std::int64_t z) {
    return static_cast<std::uint64_t>((x * 73856093) ^ (y * 19349663) ^ (z * 83492791));
  };
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> grid;
  for (std::size_t i = 0; i < n; ++i) {
    const double radius = 0.4 * diameter[i];
    Eigen::Vector3d best;
    double best_overlap = std::numeric_limits<double>::infinity();
    for (int attempt = 0; attempt < 40 && best_overlap > 0.0; ++attempt) {
      const Eigen::Vector3d p = random_point(domain, random, 0.0);
      const auto key = cell_key(p);
      double overlap = 0.0;
      for (std::int64_t dx = -1; dx <= 1; ++dx) {
        for (std::int64_t dy = -1; dy <= 1; ++dy) {
          for (std::int64_t dz = -1; dz <= 1; ++dz) {
            const auto it = grid.find(hash(key[0] + dx, key[1] + dy, key[2] + dz));
            if (it == grid.end()) continue;
            for (std::uint32_t j : it->second) {
              const double gap = (seeds.position[j] - p).norm() - radius - 0.4 * diameter[j];
              overlap = std::max(overlap, -gap);
            }
          }
        }
      }
      if (overlap < best_overlap) {
        best_overlap = overlap;
        best = p;
      }
    }
    seeds.position.push_back(best);
    seeds.radius[i] = 0.5 * diameter[i];
    const auto key = cell_key(best);
    grid[hash(key[0], key[1], key[2])].push_back(static_cast<std::uint32_t>(i));
  }

  // Optimisation.
  const double target_sphericity = 1.0 - m.roundness_mean;
  SeedSet best = seeds;
  double best_objective = std::numeric_limits<double>::infinity();
  std::size_t best_hidden = 0;
  int iterations = 0;
  std::vector<double> squared(n);
  for (int it = 0; it <= m.iterations; ++it) {
    if (report && report->progress) {
      report->progress("morphology iteration " + std::to_string(it) + "/" +
                       std::to_string(m.iterations));
    }
    std::size_t hidden = 0;
    const auto cells = laguerre_cells(seeds, domain, &hidden);
    const CellMeasures measures = measure_cells(cells);
    const MorphologyStats stats = stats_of(measures, m);
    const double objective =
        stats.ks_diameq + stats.ks_roundness + static_cast<double>(hidden) / static_cast<double>(n);
    if (objective < best_objective) {
      best_objective = objective;
      best = seeds;
      best_hidden = hidden;
    }
    iterations = it;
    if (it == m.iterations) break;
    const double lloyd = std::clamp((target_sphericity - stats.sphericity_mean) / 0.02, 0.0, 1.0);
    for (std::size_t i = 0; i < n; ++i) {
      double w = seeds.radius[i] * seeds.radius[i];
      if (measures.volume[i] > 0 && measures.surface[i] > 0) {
        const double r_eq = std::cbrt(3.0 * measures.volume[i] / (4.0 * std::numbers::pi));
        w += 0.5 * 4.0 * r_eq * (target_volume[i] - measures.volume[i]) / measures.surface[i];
        seeds.position[i] += lloyd * (measures.centroid[i] - seeds.position[i]);
      } else {
        w += 0.25 * diameter[i] * diameter[i];  // hidden or empty: grow it back
      }
      squared[i] = w;
    }
    // Weights enter the power distance only through differences: shift them so the smallest is 0.
    const double shift = *std::min_element(squared.begin(), squared.end());
    for (std::size_t i = 0; i < n; ++i)
      seeds.radius[i] = std::sqrt(std::max(squared[i] - shift, 0.0));
  }
  if (report) {
    report->iterations = iterations;
    report->hidden_seeds = best_hidden;
  }
  return best;
}

}  // namespace gbm::geometry
