#pragma once
/// @file material.hpp
/// Material parameters in SI units, as plain structs. Filled and validated by `io/scene`.

namespace gbm::model {

/// Linear-elastic grain material.
struct GrainMaterial {
  double young = 12.0e9;    ///< Young's modulus E (Pa)
  double poisson = 0.27;    ///< Poisson's ratio nu (-), in (-1, 0.5)
  double density = 2188.0;  ///< density (kg/m3)
};

/// Sub-contact (grain interface) material: springs with a Coulomb slip law and tension cut-off.
struct ContactMaterial {
  double normal_stiffness = 40.0e12;               ///< Kn (Pa/m); 40 GPa/mm
  double shear_stiffness = 20.0e12;                ///< Ks (Pa/m)
  double tensile_strength = 7.6e6;                 ///< T (Pa)
  double cohesion = 31.2e6;                        ///< c (Pa)
  double friction = 0.47123889803846897;           ///< phi (rad); 27 deg
  double residual_friction = 0.10471975511965977;  ///< phi_r (rad); 6 deg
};

struct Material {
  GrainMaterial grain;
  ContactMaterial contact;
};

}  // namespace gbm::model
