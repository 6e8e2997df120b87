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

# Material calibrated to the paper's Table 1 (docs/protocols.md, "Calibration"), with the
# adaptive rate, damping 0.7, the measured mass bound and the strengths scattered over grain
# boundaries; with this scene it gives E 11.89 GPa, Poisson 0.262, UCS 51.05 MPa and
# (brazilian.toml) a Brazilian strength of 3.54 MPa. The paper's own Table 2 values were: grain
# E 12 GPa, Kn 40 GPa/mm, Ks 20 GPa/mm, T 7.6 MPa, c 31.2 MPa, the same on every sub-contact.
# Grain material: linear elastic.
[material.grain]
young = "13.0391 GPa"
poisson = 0.27
density = "2188 kg/m3"

# Sub-contacts between grains: springs per unit area, tension cut-off, Coulomb slip with cohesion.
# T and c are means: on each grain boundary both are scaled by one factor of mean 1 and standard
# deviation 0.3 (seeded), so that weak boundaries break first and the failure localises.
[material.contact]
normal_stiffness = "43.4635 GPa/mm"
shear_stiffness = "21.7318 GPa/mm"
tensile_strength = "4.3668 MPa"
cohesion = "28.9 MPa"
friction = "27 deg"
residual_friction = "6 deg"
strength_scatter = 0.3
strength_seed = 1

# The mechanical cycle (docs/solver.md): quasi-static with mass scaling to the measured largest
# eigenvalue, local damping 0.7; all cores; no body force; contact search between grains that were
# not neighbours off (on an intact specimen it would add unbonded edge and vertex contacts, see
# docs/solver.md).
[solver]
mode = "quasi-static"
damping = 0.7
safety = 0.5
mass_bound = "measured"
threads = 0
serial = false
gravity = [0, 0, 0]
runaway_fraction = 0.25
contact_search = false
skin = "0.1 mm"
contact_gap = "0.05 mm"

# The laboratory test that `gbm run` runs (docs/protocols.md): uniaxial compression between
# frictionless platens at an adaptive rate (fast while the specimen is elastic, slower as it
# cracks, 5e-8 per cycle where cracks run away), from 40 MPa under a servo on the lateral strain
# that follows the specimen down its post-peak branch (the lateral expansion grows at 2e-8 per
# cycle), stopped below 70 % of the peak, at 2 % strain or at 0.5 % lateral expansion; a record
# every 100 cycles; snapshots at 50 % and 100 % of the peak and at the end; the axial gauges 10 mm
# from the ends.
[protocol]
kind = "ucs"
rate_control = "adaptive"
max_strain_rate = "4e-7 1/s"
min_strain_rate = "5e-8 1/s"
crack_target = "6e-6 1/s"
ratio_target = 0.1
ratio_interval = 10
platen_friction = false
stop_fraction = 0.7
strain_limit = 0.02
record_interval = 100
snapshots = [0.5, 1.0]
gauge_end_offset = "10 mm"
post_peak = "lateral"
lateral_from = "40 MPa"
lateral_rate = "2e-8 1/s"
lateral_response = 100
lateral_limit = 0.005
)toml";
}

}  // namespace gbm::io
