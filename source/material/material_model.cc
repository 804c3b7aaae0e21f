#include <deal.II/base/utilities.h>
#include <hyfrac/material/hypoelastic.h>
#include <hyfrac/material/material_model.h>

namespace hyfrac
{
  using namespace dealii;

  void
  declare_material_parameters(ParameterHandler &prm)
  {
    prm.declare_entry(
      "Model",
      "hypoelastic",
      Patterns::Selection("hypoelastic"),
      "Constitutive model. 'hypoelastic': isotropic linear hypoelasticity "
      "with the Truesdell stress rate (equation 5 of the paper without "
      "plasticity and damage).");
    prm.declare_entry("Density",
                      "7850",
                      Patterns::Double(),
                      "Mass density in the initial state (kg/m^3).");
    prm.declare_entry("Young's modulus",
                      "210e9",
                      Patterns::Double(),
                      "Young's modulus E (Pa).");
    prm.declare_entry("Poisson's ratio",
                      "0.3",
                      Patterns::Double(),
                      "Poisson's ratio nu, -1 < nu < 0.5 (dimensionless).");
  }

  std::unique_ptr<MaterialModel>
  create_material_model(ParameterHandler               &prm,
                        const ParameterFile            &file,
                        const std::vector<std::string> &path)
  {
    const double density = prm.get_double("Density");
    const double young   = prm.get_double("Young's modulus");
    const double nu      = prm.get_double("Poisson's ratio");
    if (!(density > 0))
      file.error(path, "Density", "must be positive");
    if (!(young > 0))
      file.error(path, "Young's modulus", "must be positive");
    if (!(nu > -1 && nu < 0.5))
      file.error(path,
                 "Poisson's ratio",
                 "must lie in (-1, 0.5); 0.5 would be incompressible, "
                 "with an infinite wave speed");
    return std::make_unique<Hypoelastic>(density, young, nu);
  }
} // namespace hyfrac
