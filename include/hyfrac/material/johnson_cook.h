#ifndef hyfrac_material_johnson_cook_h
#define hyfrac_material_johnson_cook_h

#include <algorithm>
#include <cmath>
#include <hyfrac/base/lanes.h>
#include <hyfrac/base/parameter_file.h>
#include <hyfrac/base/small_matrix.h>

namespace hyfrac
{
  /**
   * The Johnson-Cook flow stress (Johnson and Cook 1983),
   *
   *   sigma_y = (A + B eps_p^n) (1 + C ln(epsdot*)) (1 - T*^m),
   *   epsdot* = max(epsdot_p / epsdot_0, 1), T* = (T - T_room) / (T_melt -
   *   T_room) clipped to [0, 1],
   *
   * the rate factor held at 1 below the reference rate as in most codes
   * (LS-DYNA *MAT_015, Abaqus), so that quasi-static loading gives the
   * quasi-static curve.
   */
  struct JohnsonCookFlow
  {
    /// Declares the entries of a "Johnson-Cook" subsection.
    static void
    declare_parameters(dealii::ParameterHandler &prm);

    /// Reads the subsection @p prm is in (at @p path of @p file).
    static JohnsonCookFlow
    parse_parameters(const dealii::ParameterHandler &prm,
                     const ParameterFile            &file,
                     const std::vector<std::string> &path);

    double A;                   ///< Pa
    double B;                   ///< Pa
    double n;                   ///< dimensionless
    double C;                   ///< dimensionless
    double reference_rate;      ///< 1/s
    double m;                   ///< dimensionless
    double room_temperature;    ///< K
    double melting_temperature; ///< K
    /// Rate of the rate factor: the effective total strain rate (true) or
    /// the plastic strain rate (false, viscoplastic form).
    bool total_strain_rate = false;

    double
    strain_hardening(const double eps_p) const
    {
      return A + (eps_p > 0 ? B * std::pow(eps_p, n) : 0.0);
    }

    /// d(A + B eps^n)/d eps; a large finite slope at eps = 0 for n < 1.
    double
    strain_hardening_slope(const double eps_p) const
    {
      const double e = std::max(eps_p, 1e-12);
      return B * n * std::pow(e, n - 1);
    }

    double
    rate_factor(const double rate) const
    {
      const double r = rate / reference_rate;
      return r > 1 ? 1 + C * std::log(r) : 1.0;
    }
  };

  /// Per-point state of a plastic material: T = double for one point,
  /// lanes::Lanes for one point per lane.
  template <typename T>
  struct PlasticStateT
  {
    T plastic_strain = lanes::splat<T>(0.0); ///< equivalent plastic strain
    T temperature    = lanes::splat<T>(0.0); ///< K
    T plastic_work   = lanes::splat<T>(0.0); ///< specific, J/kg
    /// (A + B eps_p^n)(1 - T*^m), the flow stress at the reference rate, Pa;
    /// it changes only in plastic steps, so elastic steps need no pow().
    /// Negative: not yet known.
    T static_yield_stress = lanes::splat<T>(-1.0);
    /// eps_p^n and T*^m of the current state, so that the next plastic step
    /// can reach its own from them by a short series (see
    /// radial_return()) instead of pow(). Negative: not yet known.
    T strain_power  = lanes::splat<T>(-1.0);
    T thermal_power = lanes::splat<T>(-1.0);
    /// The plastic strain increment of the last step (0 if it was elastic),
    /// the first guess of the next return.
    T last_increment = lanes::splat<T>(0.0);
  };

  using PlasticState = PlasticStateT<double>;

  /// Calls @p f(a.x, b.x) for every field x of two plastic states (to move
  /// points into and out of lanes).
  template <class A, class B, class F>
  HYFRAC_INLINE void
  for_each_field(A &a, B &b, const F &f)
  {
    f(a.plastic_strain, b.plastic_strain);
    f(a.temperature, b.temperature);
    f(a.plastic_work, b.plastic_work);
    f(a.static_yield_stress, b.static_yield_stress);
    f(a.strain_power, b.strain_power);
    f(a.thermal_power, b.thermal_power);
    f(a.last_increment, b.last_increment);
  }

  /**
   * J2 radial return (Wilkins; Simo and Hughes 1998, box 3.1) of the trial
   * stress @p stress over the step @p dt, with the Johnson-Cook flow stress
   * at the state's temperature (the temperature of the step's start: the
   * usual staggered explicit update). The increment d eps_p solves
   *
   *   q_trial - 3 G d eps_p = sigma_y(eps_p + d eps_p, d eps_p / dt, T)
   *
   * by a Newton iteration safeguarded by bisection (the rate term makes the
   * right-hand side steep near zero), converged to 1e-12 of q_trial. Only
   * the deviator changes. The plastic work sigma_y d eps_p / rho heats the
   * point by eta / c of it (equation 6 of the paper with the efficiency
   * ratio eta). Returns d eps_p.
   *
   * With @p total_rate (not null) the rate factor takes that strain rate
   * (the effective total deviatoric rate of the step, the form most
   * explicit codes use) instead of d eps_p / dt, and is fixed during the
   * iteration. With @p log_rate (not null) it also gives ln(epsdot /
   * epsdot_0) of the step (0 below the reference rate, and in elastic
   * steps), for the damage law.
   *
   * T is double or lanes::Lanes: the same iteration runs on four points at
   * once, each lane until it has converged.
   */
  template <typename T>
  T
  radial_return(const JohnsonCookFlow &flow,
                const double           shear_modulus,
                const double           dt,
                const T                density,
                const double           specific_heat,
                const double           efficiency,
                Sym3T<T>              &stress,
                PlasticStateT<T>      &state,
                const T               *total_rate,
                T                     *log_rate = nullptr);

  /// The scalar form, @p total_rate < 0 for the plastic strain rate.
  inline double
  radial_return(const JohnsonCookFlow &flow,
                const double           shear_modulus,
                const double           dt,
                const double           density,
                const double           specific_heat,
                const double           efficiency,
                Sym3                  &stress,
                PlasticState          &state,
                const double           total_rate = -1)
  {
    return radial_return<double>(flow,
                                 shear_modulus,
                                 dt,
                                 density,
                                 specific_heat,
                                 efficiency,
                                 stress,
                                 state,
                                 total_rate >= 0 ? &total_rate : nullptr);
  }
} // namespace hyfrac

#endif
