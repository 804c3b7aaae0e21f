#include <hyfrac/material/equation_of_state.h>

namespace hyfrac
{
  using namespace dealii;

  void
  EquationOfState::declare_parameters(ParameterHandler &prm)
  {
    // Defaults: OFHC copper (doc/references.md; Steinberg's tables, as in
    // LS-DYNA and Autodyn libraries).
    prm.declare_entry("Bulk sound speed",
                      "3940",
                      Patterns::Double(),
                      "c0 of the linear shock-velocity fit Us = c0 + s up "
                      "(m/s); Mie-Grueneisen only. Sets the bulk modulus "
                      "rho0 c0^2 in place of the one of the elastic "
                      "constants, which then give only the shear modulus.");
    prm.declare_entry("Hugoniot slope",
                      "1.489",
                      Patterns::Double(),
                      "s of Us = c0 + s up (dimensionless); Mie-Grueneisen "
                      "only.");
    prm.declare_entry("Grueneisen gamma",
                      "2.02",
                      Patterns::Double(),
                      "Grueneisen parameter gamma0 at the reference density "
                      "(dimensionless), with gamma rho = gamma0 rho0; "
                      "Mie-Grueneisen only.");
  }

  EquationOfState
  EquationOfState::parse_parameters(const ParameterHandler         &prm,
                                    const ParameterFile            &file,
                                    const std::vector<std::string> &path,
                                    const Type                      type,
                                    const double bulk_modulus,
                                    const double reference_density)
  {
    EquationOfState eos;
    eos.type                = type;
    eos.reference_density   = reference_density;
    eos.bulk_modulus        = bulk_modulus;
    eos.hugoniot_slope      = 1;
    eos.grueneisen          = 0;
    eos.largest_compression = 1e300;
    if (type == Type::linear)
      return eos;

    const double c0    = prm.get_double("Bulk sound speed");
    eos.hugoniot_slope = prm.get_double("Hugoniot slope");
    eos.grueneisen     = prm.get_double("Grueneisen gamma");
    if (!(c0 > 0))
      file.error(path, "Bulk sound speed", "must be positive");
    if (!(eos.hugoniot_slope >= 1 && eos.hugoniot_slope < 10))
      file.error(path,
                 "Hugoniot slope",
                 "must lie in [1, 10); measured values are 1 to 2");
    if (!(eos.grueneisen >= 0 && eos.grueneisen < 10))
      file.error(path, "Grueneisen gamma", "must lie in [0, 10)");
    eos.bulk_modulus = reference_density * c0 * c0;
    // 90 % of the way to the pole of the Hugoniot (a density 1 / (1 - 0.9 /
    // s) times rho0 at most: 2.5 rho0 for copper, far beyond any impact).
    if (eos.hugoniot_slope > 1)
      eos.largest_compression = 0.9 / (eos.hugoniot_slope - 1);
    return eos;
  }
} // namespace hyfrac
