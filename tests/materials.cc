// Constitutive updates at one quadrature point against closed forms
// (proportional loading, where the radial return is exact for any step):
//
// 1. Pure shear through yield, linear (n = 1) and power-law (OFHC copper's
//    n = 0.31) hardening: the point stays on sqrt(3) tau = A + B eps_p^n, and
//    the engineering shear equals tau / G + sqrt(3) eps_p (within 1e-6).
// 2. Uniaxial strain through yield: eps = (q + 3 G eps_p) / (2 G) with
//    q = sigma_y(eps_p), and the mean stress is K eps (within 1e-6).
// 3. Rate factor: steady plastic flow at a shear rate gammadot gives
//    sqrt(3) tau = A (1 + C ln(gammadot / (sqrt(3) epsdot_0))).
// 4. Temperature factor: yield at A (1 - T*^m) at a fixed temperature.
// 5. Adiabatic heating, perfect plasticity: T - T0 = eta A eps_p / (rho c)
//    (equation 6), within 1e-8.

#include "tests.h"

#include <hyfrac/material/johnson_cook.h>

using namespace hyfrac;
using namespace hyfrac_test;

namespace
{
  // OFHC copper (REFERENCES.md): the Johnson-Cook constants, E, nu, rho, c.
  const double E = 124e9, nu = 0.34, G = E / (2 * (1 + nu)),
               K = E / (3 * (1 - 2 * nu)), rho = 8960, c = 383;

  JohnsonCookFlow
  copper(const double n, const double C)
  {
    return {90e6, 292e6, n, C, 1.0, 1.09, 298, 1356};
  }

  void
  pure_shear(const double n, const std::string &label)
  {
    const JohnsonCookFlow flow = copper(n, 0);
    PlasticState          state;
    state.temperature = 298;
    Sym3         stress{};
    const double step = 1e-5, dt = 1e-3;
    double       gamma = 0, surface = 0, curve = 0;
    for (unsigned int i = 0; i < 20000; ++i) // to gamma = 0.2
    {
      stress[3] += G * step;
      gamma += step;
      // Isothermal (efficiency 0): the hardening curve alone.
      radial_return(flow, G, dt, rho, c, 0, stress, state);
      const double tau = stress[3];
      if (state.plastic_strain > 0)
        surface
          = std::max(surface,
                     std::abs(std::sqrt(3.0) * tau
                              - flow.strain_hardening(state.plastic_strain))
                       / flow.A);
      curve
        = std::max(curve,
                   std::abs(gamma
                            - (tau / G + std::sqrt(3.0) * state.plastic_strain))
                     / gamma);
    }
    std::cout << label << ": eps_p = " << state.plastic_strain
              << ", tau = " << stress[3] << std::endl;
    check(label + ": on the yield surface", surface, 0, 1e-6);
    check(label + ": gamma = tau / G + sqrt(3) eps_p", curve, 0, 1e-6);
  }

  void
  uniaxial_strain()
  {
    const JohnsonCookFlow flow = copper(0.31, 0);
    PlasticState          state;
    state.temperature = 298;
    Sym3         stress{};
    const double lambda = K - 2 * G / 3, step = 1e-5;
    double       eps = 0, curve = 0, mean = 0;
    for (unsigned int i = 0; i < 10000; ++i)
    {
      stress[0] += (lambda + 2 * G) * step;
      stress[1] += lambda * step;
      stress[2] += lambda * step;
      eps += step;
      radial_return(flow, G, 1e-3, rho, c, 0.9, stress, state);
      const double q = stress[0] - stress[1];
      curve
        = std::max(curve,
                   std::abs(eps - (q + 3 * G * state.plastic_strain) / (2 * G))
                     / eps);
      mean = std::max(mean,
                      std::abs(small_matrix::trace(stress) / 3 - K * eps)
                        / (K * eps));
    }
    check("uniaxial strain: eps = (q + 3 G eps_p) / (2 G)", curve, 0, 1e-6);
    check("uniaxial strain: mean stress = K eps", mean, 0, 1e-6);
  }

  void
  rate_factor()
  {
    JohnsonCookFlow flow = copper(1, 0.025);
    flow.B               = 0; // perfect plasticity: the rate alone matters
    PlasticState state;
    state.temperature = 298;
    Sym3         stress{};
    const double gamma_rate = 1e4, dt = 1e-8; // 1/s, s
    for (unsigned int i = 0; i < 200000; ++i)
    {
      stress[3] += G * gamma_rate * dt;
      radial_return(flow, G, dt, rho, c, 0, stress, state);
    }
    const double expected
      = flow.A
        * (1
           + flow.C
               * std::log(gamma_rate / (std::sqrt(3.0) * flow.reference_rate)));
    check("rate factor: steady flow stress",
          std::sqrt(3.0) * stress[3],
          expected,
          1e-6);

    // The total-rate form: the effective rate of pure shear is
    // gammadot / sqrt(3), and steady flow gives the same stress.
    PlasticState total;
    total.temperature = 298;
    Sym3 shear{};
    for (unsigned int i = 0; i < 200000; ++i)
    {
      shear[3] += G * gamma_rate * dt;
      radial_return(
        flow, G, dt, rho, c, 0, shear, total, gamma_rate / std::sqrt(3.0));
    }
    check("rate factor, total-rate form: steady flow stress",
          std::sqrt(3.0) * shear[3],
          expected,
          1e-6);
  }

  void
  thermal_factor()
  {
    const JohnsonCookFlow flow = copper(1, 0);
    PlasticState          state;
    state.temperature = 800;
    Sym3 stress{};
    // Load in small steps until the first plastic step, then compare the
    // flow stress there with A (1 - T*^m), no hardening yet to speak of.
    while (state.plastic_strain == 0)
    {
      stress[3] += G * 1e-7;
      radial_return(flow, G, 1, rho, c, 0, stress, state);
    }
    const double t_star   = (800.0 - 298) / (1356 - 298);
    const double expected = flow.strain_hardening(state.plastic_strain)
                            * (1 - std::pow(t_star, 1.09));
    check("thermal factor: flow stress at 800 K",
          std::sqrt(3.0) * stress[3],
          expected,
          1e-10);
  }

  void
  adiabatic_heating()
  {
    JohnsonCookFlow flow = copper(1, 0);
    flow.B               = 0;
    flow.m               = 1e6; // no thermal softening below melting
    PlasticState state;
    state.temperature = 298;
    Sym3 stress{};
    for (unsigned int i = 0; i < 10000; ++i)
    {
      stress[3] += G * 1e-4;
      radial_return(flow, G, 1e-3, rho, c, 0.9, stress, state);
    }
    const double rise = 0.9 * flow.A * state.plastic_strain / (rho * c);
    std::cout << "adiabatic heating: eps_p = " << state.plastic_strain
              << ", dT = " << state.temperature - 298 << " K" << std::endl;
    check("adiabatic heating: dT = eta A eps_p / (rho c)",
          state.temperature - 298,
          rise,
          1e-8);
  }
} // namespace

int
main()
{
  pure_shear(1, "pure shear, linear hardening");
  pure_shear(0.31, "pure shear, power-law hardening");
  uniaxial_strain();
  rate_factor();
  thermal_factor();
  adiabatic_heating();
}
