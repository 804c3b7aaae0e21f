#ifndef hyfrac_material_hypoelastic_h
#define hyfrac_material_hypoelastic_h

#include <hyfrac/base/lanes.h>
#include <hyfrac/base/small_matrix.h>
#include <hyfrac/material/material_model.h>

namespace hyfrac
{
  /**
   * Isotropic linear hypoelasticity with the Truesdell stress rate,
   * equation (5) of the paper without plasticity and damage:
   *
   *   Truesdell_rate(sigma) = lambda tr(D) I + 2 mu D.
   *
   * The objective part of the rate (the push-forward with the incremental
   * deformation gradient) is done by the element kernel for every model;
   * this law supplies only the material increment and its wave speed.
   */
  class Hypoelastic : public MaterialModel
  {
  public:
    Hypoelastic(const double density,
                const double youngs_modulus,
                const double poisson_ratio);

    double
    reference_step_speed() const override
    {
      return step_speed;
    }

    double
    bulk_modulus() const override
    {
      return lambda + 2 * mu / 3;
    }

    double
    reference_density() const override
    {
      return density;
    }

    double
    update_elements(const ElementArrays &arrays,
                    const unsigned int   begin,
                    const unsigned int   end,
                    const double         dt) const override;

    double
    elastic_energy_density(const Sym3 &stress) const override;

    /// The material part of the stress increment over @p dt at the
    /// rate of deformation @p d (both in the mid-step configuration).
    template <typename T>
    Sym3T<T>
    increment(const Sym3T<T> &d, const double dt) const
    {
      const T      l = lambda * dt * small_matrix::trace(d);
      const double g = 2.0 * mu * dt;
      return {{l + g * d[0],
               l + g * d[1],
               l + g * d[2],
               g * d[3],
               g * d[4],
               g * d[5]}};
    }

    /// The stored stress is the Cauchy stress: the transported stress plus
    /// the increment; the stable-step rate is (step_speed / L)^2 at the
    /// current density rho0 V0 / V.
    template <typename T>
    T
    update(Sym3T<T>       &stress,
           const Sym3T<T> &increment,
           const Sym3T<T> &,
           const double,
           const unsigned int,
           const T volume_ratio,
           const T inverse_length2) const
    {
      for (unsigned int k = 0; k < 6; ++k)
        stress[k] += increment[k];
      return (step_speed * step_speed) * volume_ratio * inverse_length2;
    }

    template <typename T>
    const Sym3T<T> &
    cauchy(const Sym3T<T> &stress, const unsigned int) const
    {
      return stress;
    }

    /// An elastic element never fails.
    template <typename T>
    lanes::Mask<T>
    intact(const unsigned int) const
    {
      return lanes::splat<T>(0.0) == lanes::splat<T>(0.0);
    }

    const double density;
    const double lambda;
    const double mu;
    /// Dilatational wave speed sqrt((lambda + 2 mu) / rho), m/s.
    const double wave_speed;
    /**
     * max(c_d, 2 sqrt(K / rho)), K the bulk modulus. L / (2 sqrt(K / rho)) is
     * the exact critical step 2 / omega_max of a regular tetrahedron with
     * lumped mass (its highest mode is volumetric): 0.87 L / c_d at nu = 0,
     * 0.64 L / c_d at nu = 0.3, 0.53 L / c_d at nu = 0.45. The plain L / c_d
     * is too long for any nu > 0, and a drop test at a CFL factor of 0.9
     * blew up with it; other shapes measured (right-corner, flat) have
     * larger critical steps than the regular tetrahedron.
     */
    const double step_speed;
  };
} // namespace hyfrac

#endif
