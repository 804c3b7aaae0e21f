#include <hyfrac/material/johnson_cook.h>

namespace hyfrac
{
  using namespace dealii;

  void
  JohnsonCookFlow::declare_parameters(ParameterHandler &prm)
  {
    // Defaults: OFHC copper (Johnson and Cook 1983, as in the Abaqus example
    // "oblique impact of a copper rod" and Uintah's material library).
    prm.declare_entry("A",
                      "90e6",
                      Patterns::Double(),
                      "Yield stress at zero plastic strain, room temperature "
                      "and the reference rate (Pa).");
    prm.declare_entry("B",
                      "292e6",
                      Patterns::Double(),
                      "Strain-hardening modulus (Pa).");
    prm.declare_entry("n",
                      "0.31",
                      Patterns::Double(),
                      "Strain-hardening exponent (dimensionless).");
    prm.declare_entry("C",
                      "0.025",
                      Patterns::Double(),
                      "Strain-rate sensitivity (dimensionless).");
    prm.declare_entry("Reference strain rate",
                      "1",
                      Patterns::Double(),
                      "epsdot_0 of the rate term (1/s).");
    prm.declare_entry("m",
                      "1.09",
                      Patterns::Double(),
                      "Thermal-softening exponent (dimensionless).");
    prm.declare_entry("Melting temperature",
                      "1356",
                      Patterns::Double(),
                      "T_melt (K).");
    prm.declare_entry(
      "Strain rate",
      "plastic",
      Patterns::Selection("plastic|total"),
      "The rate in the rate factor: 'plastic', the step's plastic strain "
      "rate (viscoplastic form, part of the return mapping); 'total', the "
      "effective deviatoric strain rate sqrt(2/3 D':D') of the step (the form "
      "of most explicit codes).");
    prm.declare_entry("Room temperature",
                      "298",
                      Patterns::Double(),
                      "T_room, below which there is no thermal softening (K).");
  }

  JohnsonCookFlow
  JohnsonCookFlow::parse_parameters(const ParameterHandler         &prm,
                                    const ParameterFile            &file,
                                    const std::vector<std::string> &path)
  {
    JohnsonCookFlow flow;
    flow.A                   = prm.get_double("A");
    flow.B                   = prm.get_double("B");
    flow.n                   = prm.get_double("n");
    flow.C                   = prm.get_double("C");
    flow.reference_rate      = prm.get_double("Reference strain rate");
    flow.m                   = prm.get_double("m");
    flow.melting_temperature = prm.get_double("Melting temperature");
    flow.room_temperature    = prm.get_double("Room temperature");
    flow.total_strain_rate   = prm.get("Strain rate") == "total";
    const auto require = [&](const bool ok, const char *entry, const char *what)
    {
      if (!ok)
        file.error(path, entry, what);
    };
    require(flow.A > 0, "A", "must be positive");
    require(flow.B >= 0, "B", "must not be negative");
    require(flow.n > 0, "n", "must be positive");
    require(flow.C >= 0, "C", "must not be negative");
    require(flow.reference_rate > 0,
            "Reference strain rate",
            "must be positive");
    require(flow.m > 0, "m", "must be positive");
    require(flow.room_temperature > 0,
            "Room temperature",
            "must be positive (K)");
    require(flow.melting_temperature > flow.room_temperature,
            "Melting temperature",
            "must exceed the room temperature");
    return flow;
  }

  double
  radial_return(const JohnsonCookFlow &flow,
                const double           shear_modulus,
                const double           dt,
                const double           density,
                const double           specific_heat,
                const double           efficiency,
                Sym3                  &stress,
                PlasticState          &state,
                const double           total_rate)
  {
    const double p = small_matrix::trace(stress) / 3;
    Sym3         s = stress;
    for (unsigned int k = 0; k < 3; ++k)
      s[k] -= p;
    // The rate factor is at least 1, so q at or below the static flow stress
    // is an elastic step.
    const double q2 = 1.5 * small_matrix::contract(s, s);
    if (state.static_yield_stress < 0)
      state.static_yield_stress = flow.strain_hardening(state.plastic_strain)
                                  * flow.thermal_factor(state.temperature);
    if (q2 <= state.static_yield_stress * state.static_yield_stress)
      return 0;
    const double q       = std::sqrt(q2);
    const double thermal = flow.thermal_factor(state.temperature);
    const double G3      = 3 * shear_modulus;
    const double fixed_factor
      = total_rate >= 0 ? flow.rate_factor(total_rate) : 1.0;
    // With the total rate the step is elastic up to the rate-raised stress.
    if (q <= state.static_yield_stress * fixed_factor)
      return 0;

    // The residual r(de) = q - 3 G de - sigma_y(eps_p + de, de / dt, T)
    // decreases in de; it is positive at 0 (checked above) and negative at
    // q / (3 G), which brackets the root. One pow() and one log() per
    // iteration give r and its slope.
    double low = 0, high = q / G3;
    double de = std::min(
      (q - state.static_yield_stress)
        / (G3 + flow.strain_hardening_slope(state.plastic_strain) * thermal),
      high);
    for (unsigned int iteration = 0; iteration < 60; ++iteration)
    {
      const double eps    = state.plastic_strain + de;
      const double power  = eps > 0 ? flow.B * std::pow(eps, flow.n) : 0.0;
      const double hard   = flow.A + power;
      const double dhard  = eps > 0 ? flow.n * power / eps : 0.0;
      const double ratio  = dt > 0 ? de / (dt * flow.reference_rate) : 0.0;
      double       factor = fixed_factor, dfactor = 0;
      if (total_rate < 0 && ratio > 1)
      {
        factor  = 1 + flow.C * std::log(ratio);
        dfactor = flow.C / de;
      }
      const double r = q - G3 * de - hard * factor * thermal;
      if (r > 0)
        low = de;
      else
        high = de;
      if (std::abs(r) <= 1e-12 * q || high - low <= 1e-16 * high)
        break;
      const double slope = -G3 - (dhard * factor + hard * dfactor) * thermal;
      double       next  = de - r / slope;
      if (!(next > low && next < high))
        next = 0.5 * (low + high);
      de = next;
    }

    const double sigma_y = q - 3 * shear_modulus * de;
    const double scale   = sigma_y / q;
    for (unsigned int k = 0; k < 6; ++k)
      stress[k] = scale * s[k];
    for (unsigned int k = 0; k < 3; ++k)
      stress[k] += p;
    const double work = sigma_y * de / density;
    state.plastic_strain += de;
    state.plastic_work += work;
    state.temperature += efficiency * work / specific_heat;
    state.static_yield_stress = flow.strain_hardening(state.plastic_strain)
                                * flow.thermal_factor(state.temperature);
    return de;
  }
} // namespace hyfrac
