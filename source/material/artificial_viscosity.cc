#include <hyfrac/material/artificial_viscosity.h>

namespace hyfrac
{
  using namespace dealii;

  void
  ArtificialViscosity::declare_parameters(ParameterHandler &prm)
  {
    // LS-DYNA's defaults (doc/references.md: Abaqus 1.2 / 0.06, Radioss 1.1 /
    // 0.05).
    prm.declare_entry("Quadratic coefficient",
                      "1.5",
                      Patterns::Double(),
                      "C_q of the von Neumann-Richtmyer term rho C_q L^2 "
                      "(tr D)^2 (dimensionless); 0 switches it off.");
    prm.declare_entry("Linear coefficient",
                      "0.06",
                      Patterns::Double(),
                      "C_l of the linear term -rho C_l c L tr D "
                      "(dimensionless); 0 switches it off.");
  }

  ArtificialViscosity
  ArtificialViscosity::parse_parameters(const ParameterHandler         &prm,
                                        const ParameterFile            &file,
                                        const std::vector<std::string> &path)
  {
    ArtificialViscosity q;
    q.quadratic = prm.get_double("Quadratic coefficient");
    q.linear    = prm.get_double("Linear coefficient");
    if (!(q.quadratic >= 0 && q.quadratic <= 10))
      file.error(path, "Quadratic coefficient", "must lie in [0, 10]");
    if (!(q.linear >= 0 && q.linear <= 1))
      file.error(path, "Linear coefficient", "must lie in [0, 1]");
    return q;
  }
} // namespace hyfrac
