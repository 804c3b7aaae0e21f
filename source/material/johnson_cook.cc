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
    const double span       = flow.melting_temperature - flow.room_temperature;
    const auto   homologous = [&](const double T)
    { return std::clamp((T - flow.room_temperature) / span, 0.0, 1.0); };
    const double t_star = homologous(state.temperature);
    if (state.static_yield_stress < 0)
    {
      state.strain_power  = state.plastic_strain > 0
                              ? std::pow(state.plastic_strain, flow.n)
                              : 0.0;
      state.thermal_power = t_star > 0 ? std::pow(t_star, flow.m) : 0.0;
      state.static_yield_stress
        = (flow.A + flow.B * state.strain_power) * (1 - state.thermal_power);
    }
    // The rate factor is at least 1, so q at or below the static flow stress
    // is an elastic step.
    const double q2 = 1.5 * small_matrix::contract(s, s);
    if (q2 <= state.static_yield_stress * state.static_yield_stress)
    {
      state.last_increment = 0;
      return 0;
    }
    const double q       = std::sqrt(q2);
    const double thermal = 1 - state.thermal_power;
    const double G3      = 3 * shear_modulus;
    const double fixed_factor
      = total_rate >= 0 ? flow.rate_factor(total_rate) : 1.0;
    // With the total rate the step is elastic up to the rate-raised stress.
    if (q <= state.static_yield_stress * fixed_factor)
    {
      state.last_increment = 0;
      return 0;
    }

    // The residual r(de) = q - 3 G de - sigma_y(eps_p + de, de / dt, T)
    // decreases in de; it is positive at 0 (checked above) and negative at
    // q / (3 G), which brackets the root. Per iteration one power (mostly a
    // series from the cached eps_p^n) and, with the plastic rate, one log().
    const double eps_old   = state.plastic_strain;
    const double slope_old = eps_old > 0
                               ? flow.n * flow.B * state.strain_power / eps_old
                               : flow.strain_hardening_slope(0);
    double       low = 0, high = q / G3;
    // Steady flow repeats the last step's increment (the best guess when the
    // rate term is on); otherwise the linearisation without it.
    double de    = state.last_increment > 0 && state.last_increment < high
                     ? state.last_increment
                     : std::min((q - state.static_yield_stress)
                               / (G3 + slope_old * thermal),
                             high);
    double power = state.strain_power;
    // ln(ratio) from ln(ratio_0) of the first iterate: the iterates stay
    // close to it, so ln(1 + y) by its series to y^6 (truncation below
    // 2e-13 for |y| <= 0.02) replaces most log() calls.
    double     log_base = -1, log_at_base = 0;
    const auto log_near = [&](const double ratio)
    {
      if (log_base > 0)
      {
        const double y = ratio / log_base - 1;
        if (std::abs(y) <= 0.02)
          return log_at_base
                 + y
                     * (1
                        - y
                            * (0.5
                               - y
                                   * (1.0 / 3
                                      - y * (0.25 - y * (0.2 - y / 6)))));
      }
      log_base    = ratio;
      log_at_base = std::log(ratio);
      return log_at_base;
    };
    for (unsigned int iteration = 0; iteration < 60; ++iteration)
    {
      const double eps = eps_old + de;
      power = power_from_nearby(eps, eps_old, state.strain_power, flow.n);
      const double hard   = flow.A + flow.B * power;
      const double dhard  = eps > 0 ? flow.n * flow.B * power / eps : 0.0;
      const double ratio  = dt > 0 ? de / (dt * flow.reference_rate) : 0.0;
      double       factor = fixed_factor, dfactor = 0;
      if (total_rate < 0 && ratio > 1)
      {
        factor  = 1 + flow.C * log_near(ratio);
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
      const double step  = -r / slope;
      double       next  = de + step;
      if (!(next > low && next < high))
        next = 0.5 * (low + high);
      else if (std::abs(step) <= 1e-9 * de)
      {
        // Newton converges quadratically: the error of this last step is
        // of the order of step^2 / de, below round-off.
        de = next;
        break;
      }
      de = next;
    }

    const double sigma_y = q - 3 * shear_modulus * de;
    const double scale   = sigma_y / q;
    for (unsigned int k = 0; k < 6; ++k)
      stress[k] = scale * s[k];
    for (unsigned int k = 0; k < 3; ++k)
      stress[k] += p;
    const double work    = sigma_y * de / density;
    state.plastic_strain = eps_old + de;
    state.last_increment = de;
    // The last iterate's power belongs to the converged de unless the loop
    // ended on the bisection bound.
    state.strain_power = power_from_nearby(state.plastic_strain,
                                           eps_old,
                                           state.strain_power,
                                           flow.n);
    state.plastic_work += work;
    state.temperature += efficiency * work / specific_heat;
    const double t_new = homologous(state.temperature);
    state.thermal_power
      = t_new > 0
          ? power_from_nearby(t_new, t_star, state.thermal_power, flow.m)
          : 0.0;
    state.static_yield_stress
      = (flow.A + flow.B * state.strain_power) * (1 - state.thermal_power);
    return de;
  }
} // namespace hyfrac
