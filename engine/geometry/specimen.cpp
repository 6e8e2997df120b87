/// @file specimen.cpp
/// The specimen spec's check against its keys' bounds (specimen.hpp).

#include "engine/geometry/specimen.hpp"

#include <vector>

#include "engine/core/diagnostics.hpp"

namespace gbm::geometry {

void validate(const SpecimenSpec& spec) {
  std::vector<Diagnostic> d;
  const DomainSpec& domain = spec.domain;
  switch (domain.kind) {
    case DomainKind::cylinder:
      check(d, bounds::diameter, domain.diameter);
      check(d, bounds::height, domain.height);
      check(d, bounds::facets, domain.facets);
      break;
    case DomainKind::box:
      for (const double edge : domain.box_size) check(d, bounds::box_edge, edge);
      break;
    case DomainKind::polyhedra:
      for (const auto& p : domain.polyhedra) {
        for (const auto& v : p.vertices) {
          for (const double x : v) check(d, bounds::vertex_coordinate, x);
        }
      }
      break;
  }
  const GrainSpec& g = spec.grains;
  const bool generated =
      domain.kind != DomainKind::polyhedra && g.tess_file.empty() && g.imported_cells == nullptr;
  if (generated) {
    check(d, bounds::count, g.count);
    check(d, bounds::diameq_sd, g.morphology.diameq_sd);
    check(d, bounds::roundness_mean, g.morphology.roundness_mean);
    check(d, bounds::roundness_sd, g.morphology.roundness_sd);
    check(d, bounds::iterations, g.morphology.iterations);
    check(d, bounds::subgrains, g.subgrains);
    // The cells in all: count x subgrains must fit the count's bound too.
    if (g.subgrains > 1 && bounds::subgrains.holds(g.subgrains) && bounds::count.holds(g.count))
      check(d, bounds::count, static_cast<double>(g.count) * g.subgrains, "grains.subgrains");
  } else if (g.subgrains != 1) {
    d.push_back(Diagnostic{"", 0, 0, "grains.subgrains", std::to_string(g.subgrains), "",
                           "1 for explicit polyhedra and imported cells",
                           "sub-grains are made for generated grains only"});
  }
  check(d, bounds::regularisation, g.regularisation);
  if (!d.empty()) throw InputError(std::move(d));
}

}  // namespace gbm::geometry
