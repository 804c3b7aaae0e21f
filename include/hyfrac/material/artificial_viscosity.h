#ifndef hyfrac_material_artificial_viscosity_h
#define hyfrac_material_artificial_viscosity_h

#include <cmath>
#include <hyfrac/base/lanes.h>
#include <hyfrac/base/parameter_file.h>

namespace hyfrac
{
  /**
   * Bulk (artificial) viscosity of von Neumann and Richtmyer with a linear
   * term (Landshoff), in compression only:
   *
   *   q = rho L (C_q L (tr D)^2 - C_l c tr D)   for tr D < 0, else 0,
   *
   * added to the pressure. It spreads a shock over a few elements and damps
   * the ringing behind it. L is the element's smallest altitude (the length
   * of its stable step), c its sound speed. The stable step shrinks to
   * L / (Q + sqrt(Q^2 + c^2)) with Q = C_l c + C_q L |tr D| (the bound of
   * LS-DYNA's and Abaqus's manuals).
   */
  struct ArtificialViscosity
  {
    /// Declares the entries of an "Artificial viscosity" subsection.
    static void
    declare_parameters(dealii::ParameterHandler &prm);

    static ArtificialViscosity
    parse_parameters(const dealii::ParameterHandler &prm,
                     const ParameterFile            &file,
                     const std::vector<std::string> &path);

    double quadratic; ///< C_q
    double linear;    ///< C_l

    bool
    active() const
    {
      return quadratic > 0 || linear > 0;
    }

    /// q (Pa) at density @p rho, length @p L, sound speed @p c and
    /// tr D = @p rate (1/s); T is double or lanes::Lanes.
    template <typename T>
    T
    pressure(const T rho, const T L, const T c, const T rate) const
    {
      return lanes::select<T>(
        rate < 0,
        rho * L * (quadratic * L * rate * rate - linear * c * rate),
        lanes::splat<T>(0.0));
    }

    /// The speed that replaces c in the stable step L / c.
    template <typename T>
    T
    step_speed(const T L, const T c, const T rate) const
    {
      const T Q = lanes::select<T>(rate < 0,
                                   linear * c - quadratic * L * rate,
                                   lanes::splat<T>(0.0));
      return Q + lanes::sqrt(Q * Q + c * c);
    }
  };
} // namespace hyfrac

#endif
