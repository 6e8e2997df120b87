#include "io/scene.hpp"

namespace gbm::io {

std::string_view default_scene_text() {
  return R"toml(# Default scene: Yunnan sandstone (the paper's specimen), calibrated to its Table 1.
# Copy this file as a template; every key is optional and takes the value shown here when omitted.
# Quantities are SI numbers (m, Pa, rad, ...) or strings with units ("50 mm", "27 deg").
# The format is documented in docs/scenes.md.

[scene]
name = "yunnan-sandstone"

# Specimen: a 50 mm x 100 mm cylinder, its curved surface replaced by 64 flat facets.
[specimen]
shape = "cylinder"
diameter = "50 mm"
height = "100 mm"
facets = 64

# Grains: 5,300 Laguerre cells from seed 1; edges shorter than 10 % of the mean grain size collapse.
[grains]
count = 5300
seed = 1
method = "laguerre"
regularisation = 0.1

# Morphology targets of the Laguerre cells (log-normal; sd of the equivalent diameter relative to
# its mean, mean and sd of 1 - sphericity) and the optimisation budget.
[grains.morphology]
diameq_sd = 0.35
roundness_mean = 0.145
roundness_sd = 0.03
iterations = 40

# Zoning: one tetrahedron per grain face triangle, fanned from the grain centroid.
[zoning]
mode = "fan"

# Material calibrated to the paper's Table 1 on the default specimens (docs/protocols.md): E 12.29
# GPa, Poisson 0.254, UCS 51.9 MPa, Brazilian strength 3.26 MPa. The paper's own Table 2 values
# were: grain E 12 GPa, Kn 40 GPa/mm, Ks 20 GPa/mm, T 7.6 MPa, c 31.2 MPa.
# Grain material: linear elastic.
[material.grain]
young = "13.4409 GPa"
poisson = 0.27
density = "2188 kg/m3"

# Sub-contacts between grains: springs per unit area, tension cut-off, Coulomb slip with cohesion.
[material.contact]
normal_stiffness = "44.803 GPa/mm"
shear_stiffness = "22.4015 GPa/mm"
tensile_strength = "3.8285 MPa"
cohesion = "19.96 MPa"
friction = "27 deg"
residual_friction = "6 deg"

# The mechanical cycle (docs/solver.md): quasi-static with mass scaling, local damping 0.8; all
# cores; no body force; contact search between grains that were not neighbours off (on an intact
# specimen it would add unbonded edge and vertex contacts, see docs/solver.md).
[solver]
mode = "quasi-static"
damping = 0.8
safety = 0.5
threads = 0
serial = false
gravity = [0, 0, 0]
runaway_fraction = 0.25
contact_search = false
skin = "0.1 mm"
contact_gap = "0.05 mm"
)toml";
}

}  // namespace gbm::io
