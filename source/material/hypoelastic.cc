#include <hyfrac/material/element_kernel.h>
#include <hyfrac/material/hypoelastic.h>

namespace hyfrac
{
  Hypoelastic::Hypoelastic(const double density,
                           const double youngs_modulus,
                           const double poisson_ratio)
      : density(density)
      , lambda(youngs_modulus * poisson_ratio
               / ((1 + poisson_ratio) * (1 - 2 * poisson_ratio)))
      , mu(youngs_modulus / (2 * (1 + poisson_ratio)))
      , wave_speed(std::sqrt((lambda + 2 * mu) / density))
      , step_speed(
          std::max(wave_speed, 2 * std::sqrt((lambda + 2 * mu / 3) / density)))
  {
  }

  double
  Hypoelastic::update_elements(const ElementArrays &arrays,
                               const unsigned int   begin,
                               const unsigned int   end,
                               const double         dt) const
  {
    return update_element_block(*this, arrays, begin, end, dt);
  }

  double
  Hypoelastic::elastic_energy_density(const Sym3 &s) const
  {
    // s : C^-1 : s / 2 with C^-1 s = (s - lambda / (3 lambda + 2 mu) tr(s) I)
    // / (2 mu).
    const double tr = small_matrix::trace(s);
    return (small_matrix::contract(s, s)
            - lambda / (3 * lambda + 2 * mu) * tr * tr)
           / (4 * mu);
  }
} // namespace hyfrac
