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
// 6. Damage (doc/materials.md): under constant triaxiality, rate and
//    temperature, phi = phi_c (eps_p - eps_D) / (eps_f - eps_D) past the
//    threshold, whatever the increments, so that phi_c is reached exactly at
//    eps_p = eps_f, with eps_f = [D1 + D2 exp(D3 sigma*)][1 + D4 ln epsdot*]
//    [1 + D5 T*] (copper's constants, Johnson and Cook 1985).
// 7. Brittle limits: the largest principal stress of a rotated
//    diag(3, -1, -2) MPa is 3 MPa; uniaxial tension fails just above the
//    tensile strength and not just below it; the spall limit acts on the
//    tensile pressure.

#include "tests.h"

#include <hyfrac/material/damage.h>
#include <hyfrac/material/johnson_cook.h>

using namespace hyfrac;
using namespace hyfrac_test;

namespace
{
  // OFHC copper (doc/references.md): the Johnson-Cook constants, E, nu, rho, c.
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

  void
  damage_growth()
  {
    JohnsonCookDamage law;
    law.D1 = 0.54, law.D2 = 4.89, law.D3 = -3.03, law.D4 = 0.014, law.D5 = 1.12,
    law.critical            = 0.3;
    const double sigma_star = 1.0 / 3, rate = 1e3, t_star = 0.2;
    const double eps_f = (0.54 + 4.89 * std::exp(-3.03 / 3))
                         * (1 + 0.014 * std::log(1e3)) * (1 + 1.12 * 0.2);
    check("Johnson-Cook fracture strain at sigma* = 1/3, epsdot* = 1e3, "
          "T* = 0.2",
          law.fracture_strain(sigma_star, rate, t_star),
          eps_f,
          1e-14);
    for (const double threshold : {0.0, 0.25})
    {
      law.threshold = threshold;
      double phi = 0, eps = 0, worst = 0;
      // Uneven increments: the threshold falls inside one.
      for (unsigned int i = 0; eps < 0.9 * eps_f; ++i)
      {
        const double de = 1e-3 * (1 + (i % 7));
        phi             = law.grow(phi,
                       eps,
                       de,
                       law.fracture_strain(sigma_star, rate, t_star));
        eps += de;
        const double expected
          = 0.3 * std::max(0.0, eps - threshold) / (eps_f - threshold);
        worst = std::max(worst, std::abs(phi - expected));
      }
      check("damage law, threshold " + std::to_string(threshold)
              + ": largest |phi - phi_c (eps - eps_D) / (eps_f - eps_D)|",
            worst,
            0,
            1e-12);
      const double last = law.grow(phi, eps, eps_f - eps, eps_f);
      check("damage law, threshold " + std::to_string(threshold)
              + ": phi = phi_c at eps_p = eps_f",
            last,
            0.3,
            1e-12);
    }
  }

  void
  brittle_limits()
  {
    // R diag(3, -1, -2) R^T with R a rotation by 0.7 rad about (1, 2, 2) / 3.
    const double a = 0.7, n[3] = {1.0 / 3, 2.0 / 3, 2.0 / 3};
    double       R[3][3];
    for (unsigned int i = 0; i < 3; ++i)
      for (unsigned int j = 0; j < 3; ++j)
        R[i][j] = (i == j) * std::cos(a) + (1 - std::cos(a)) * n[i] * n[j];
    R[0][1] -= std::sin(a) * n[2], R[1][0] += std::sin(a) * n[2];
    R[0][2] += std::sin(a) * n[1], R[2][0] -= std::sin(a) * n[1];
    R[1][2] -= std::sin(a) * n[0], R[2][1] += std::sin(a) * n[0];
    const double lambda[3] = {3e6, -1e6, -2e6};
    double       S[3][3]   = {};
    for (unsigned int i = 0; i < 3; ++i)
      for (unsigned int j = 0; j < 3; ++j)
        for (unsigned int k = 0; k < 3; ++k)
          S[i][j] += R[i][k] * lambda[k] * R[j][k];
    const Sym3 s = {{S[0][0], S[1][1], S[2][2], S[0][1], S[1][2], S[0][2]}};
    check("largest principal stress of a rotated diag(3, -1, -2) MPa",
          FailureStrength::largest_eigenvalue(s, small_matrix::contract(s, s)),
          3e6,
          1e-12);

    FailureStrength strength;
    strength.tensile    = 40e6;
    const auto uniaxial = [](const double T) {
      return Sym3{{2 * T / 3, -T / 3, -T / 3, 0, 0, 0}};
    };
    check_true("uniaxial tension: fails at 1.000001 times the tensile "
               "strength, holds at 0.999999 times",
               strength.exceeded(uniaxial(40.00004e6), -40.00004e6 / 3)
                 && !strength.exceeded(uniaxial(39.99996e6), -39.99996e6 / 3));
    FailureStrength spall;
    spall.spall = 1e9;
    check_true("spall: fails at a tensile pressure above the spall strength "
               "only",
               spall.exceeded(Sym3{}, -1.000001e9)
                 && !spall.exceeded(Sym3{}, -0.999999e9)
                 && !spall.exceeded(Sym3{}, 5e9));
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
  damage_growth();
  brittle_limits();
}
