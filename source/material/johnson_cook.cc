#include <hyfrac/material/johnson_cook.h>

namespace hyfrac
{
  double
  radial_return(const JohnsonCookFlow &flow,
                const double           shear_modulus,
                const double           dt,
                const double           density,
                const double           specific_heat,
                const double           efficiency,
                Sym3                  &stress,
                PlasticState          &state)
  {
    const double p = small_matrix::trace(stress) / 3;
    Sym3         s = stress;
    for (unsigned int k = 0; k < 3; ++k)
      s[k] -= p;
    const double q = std::sqrt(1.5 * small_matrix::contract(s, s));
    const double thermal = flow.thermal_factor(state.temperature);
    const auto   residual = [&](const double de) {
      const double rate = dt > 0 ? de / dt : 0.0;
      return q - 3 * shear_modulus * de -
             flow.strain_hardening(state.plastic_strain + de) *
               flow.rate_factor(rate) * thermal;
    };
    if (residual(0) <= 0)
      return 0;

    // residual is decreasing in de; it is positive at 0 and negative at
    // q / (3 G), which brackets the root.
    double low = 0, high = q / (3 * shear_modulus);
    double de = std::min(residual(0) / (3 * shear_modulus +
                                        flow.strain_hardening_slope(
                                          state.plastic_strain) *
                                          thermal),
                         high);
    for (unsigned int iteration = 0; iteration < 60; ++iteration)
      {
        const double r = residual(de);
        if (r > 0)
          low = de;
        else
          high = de;
        if (std::abs(r) <= 1e-13 * q || high - low <= 1e-16 * high)
          break;
        // Newton step with the derivative of the flow stress.
        const double rate    = dt > 0 ? de / dt : 0.0;
        const double hard    = flow.strain_hardening(state.plastic_strain + de);
        const double dhard   = flow.strain_hardening_slope(state.plastic_strain + de);
        const double factor  = flow.rate_factor(rate);
        const double dfactor = rate / flow.reference_rate > 1 && de > 0 ?
                                 flow.C / de :
                                 0.0;
        const double slope =
          -3 * shear_modulus - (dhard * factor + hard * dfactor) * thermal;
        double next = de - r / slope;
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
    return de;
  }
} // namespace hyfrac
