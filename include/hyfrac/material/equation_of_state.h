#ifndef hyfrac_material_equation_of_state_h
#define hyfrac_material_equation_of_state_h

#include <algorithm>
#include <hyfrac/base/lanes.h>
#include <hyfrac/base/parameter_file.h>

namespace hyfrac
{
  /**
   * The hydrostatic part of equation (5): the pressure p(J, E) (positive in
   * compression) from the volume ratio J = V / V0 = rho0 / rho and the
   * internal energy per unit reference volume E = rho0 e.
   *
   * Both forms are affine in E, p = cold(J) + gamma E, so the internal
   * energy update that uses the pressure of the step's end (equation 7) has
   * a closed form.
   *
   * - linear: p = K mu, mu = rho / rho0 - 1 = 1 / J - 1, with the bulk
   *   modulus K of the elastic constants; no energy dependence.
   * - Mie-Grueneisen (equation 8) with gamma rho = gamma0 rho0, LS-DYNA's
   *   *EOS_GRUNEISEN with a = 0 and S2 = S3 = 0 (doc/references.md):
   *   p = p_H(mu) + gamma0 (E - E_H(mu)), where the Hugoniot of the linear
   *   Us-up fit is p_H = rho0 c0^2 mu (1 + mu) / (1 - (s - 1) mu)^2 and
   *   E_H = p_H mu / (2 (1 + mu)) the energy the Rankine-Hugoniot jump
   *   puts into the shocked material; so p = (1 - gamma0 mu / (2 (1 +
   *   mu))) p_H + gamma0 E in compression, and rho0 c0^2 mu + gamma0 E in
   *   tension.
   */
  struct EquationOfState
  {
    enum class Type
    {
      linear,
      mie_grueneisen
    };

    /// Declares the entries of an "Equation of state" subsection.
    static void
    declare_parameters(dealii::ParameterHandler &prm);

    /// Reads the subsection @p prm is in; @p bulk_modulus and
    /// @p reference_density come from the material.
    static EquationOfState
    parse_parameters(const dealii::ParameterHandler &prm,
                     const ParameterFile            &file,
                     const std::vector<std::string> &path,
                     const Type                      type,
                     const double                    bulk_modulus,
                     const double                    reference_density);

    Type   type;
    double reference_density; ///< rho0, kg/m^3
    double bulk_modulus;      ///< K = rho0 c0^2, Pa
    double hugoniot_slope;    ///< s (Mie-Grueneisen)
    double grueneisen;        ///< gamma0 (Mie-Grueneisen; 0 for linear)
    /// Compressions beyond this mu are treated as this mu (the Hugoniot's
    /// pole is at mu = 1 / (s - 1)).
    double largest_compression;

    /// p = cold + gamma0 E: the energy-independent part at @p volume_ratio,
    /// and (in @p slope) its derivative d cold / d mu. T is double or
    /// lanes::Lanes.
    template <typename T>
    T
    cold_pressure(const T volume_ratio, T &slope) const
    {
      const T mu = 1 / volume_ratio - 1;
      // Tension (and the linear form): K mu.
      if (type == Type::linear)
      {
        slope = lanes::splat<T>(bulk_modulus);
        return bulk_modulus * mu;
      }
      const T m     = lanes::min(lanes::max(mu, lanes::splat<T>(0.0)),
                             lanes::splat<T>(largest_compression));
      const T denom = 1 / (1 - (hugoniot_slope - 1) * m);
      const T ph    = bulk_modulus * m * (1 + m) * denom * denom;
      // With D = 1 - (s - 1) mu: d p_H / d mu
      // = K ((1 + 2 mu) / D^2 + 2 (s - 1) mu (1 + mu) / D^3).
      const T dph
        = bulk_modulus * denom * denom
          * ((1 + 2 * m) + 2 * (hugoniot_slope - 1) * m * (1 + m) * denom);
      // p_H - gamma0 E_H = f p_H, f = 1 - gamma0 mu / (2 (1 + mu)); with
      // 1 / (1 + m) = J clamped as m is (no division in the kernel).
      const T inverse
        = lanes::min(lanes::max(volume_ratio,
                                lanes::splat<T>(1 / (1 + largest_compression))),
                     lanes::splat<T>(1.0));
      const T    f          = 1 - 0.5 * grueneisen * m * inverse;
      const T    df         = -0.5 * grueneisen * inverse * inverse;
      const auto compressed = mu > 0;
      slope                 = lanes::select<T>(compressed,
                               f * dph + df * ph,
                               lanes::splat<T>(bulk_modulus));
      return lanes::select<T>(compressed, f * ph, bulk_modulus * mu);
    }

    /**
     * The squared bulk sound speed dp/drho along an isentrope at the state
     * (J, p): (d cold / d mu + gamma0 p J^2) / rho0, since dE = -p dJ and
     * dJ / dmu = -J^2. Never below a tenth of the reference value, so that
     * deep tension cannot stretch the stable step without bound.
     */
    template <typename T>
    T
    sound_speed_squared(const T volume_ratio,
                        const T slope,
                        const T pressure) const
    {
      const T c2 = (slope + grueneisen * pressure * volume_ratio * volume_ratio)
                   * (1 / reference_density);
      return lanes::max(c2,
                        lanes::splat<T>(0.1 * bulk_modulus
                                        / reference_density));
    }
  };

  /// Per-point hydrostatic state of a material with an equation of state.
  struct HydroState
  {
    /// Internal energy per unit reference volume, E = rho0 e, J/m^3.
    double energy = 0;
    /// The equation of state's pressure p(J, E), Pa; in a failed element,
    /// the pressure when it failed.
    double pressure = 0;
    /// The bulk viscosity q of the last step, Pa.
    double viscous_pressure = 0;
    /// The pressure in the Cauchy stress: p as damage lets it act, plus q.
    double total_pressure = 0;
    /// J = V / V0 at the end of the last step.
    double volume_ratio = 1;
    /// Work of q since the start, per unit reference volume, J/m^3.
    double viscous_work = 0;
  };
} // namespace hyfrac

#endif
