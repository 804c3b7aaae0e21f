#ifndef hyfrac_material_johnson_cook_plasticity_h
#define hyfrac_material_johnson_cook_plasticity_h

#include <hyfrac/material/hypoelastic.h>
#include <hyfrac/material/johnson_cook.h>

namespace hyfrac
{
  /**
   * Truesdell-rate hypo-elasto-plasticity with the Johnson-Cook flow stress
   * and adiabatic heating: the deviatoric part of equation (5) of the paper
   * (the hydrostatic part is still the linear elastic one; the equations of
   * state come next) and equation (6) for the temperature.
   *
   * The elastic trial stress is the hypoelastic update (objective transport
   * plus the elastic increment); its deviator is returned to the yield
   * surface by radial_return(). State per element: equivalent plastic
   * strain, temperature, specific plastic work (SolidModel::plastic_state).
   */
  class JohnsonCookPlasticity : public MaterialModel
  {
  public:
    JohnsonCookPlasticity(const Hypoelastic     &elastic,
                          const JohnsonCookFlow &flow,
                          const double           specific_heat,
                          const double           heat_fraction,
                          const double           initial_temperature,
                          const bool             nodal_pressure);

    double
    reference_density() const override
    {
      return elastic.density;
    }

    double
    update_elements(SolidModel        &solid,
                    const unsigned int begin,
                    const unsigned int end,
                    const double       dt) const override;

    double
    elastic_energy_density(const Sym3 &stress) const override
    {
      return elastic.elastic_energy_density(stress);
    }

    bool
    has_plastic_state() const override
    {
      return true;
    }

    double
    initial_temperature() const override
    {
      return start_temperature;
    }

    bool
    uses_nodal_pressure() const override
    {
      return nodal_pressure;
    }

    const Hypoelastic     elastic;
    const JohnsonCookFlow flow;
    const double          specific_heat;     ///< J/(kg K)
    const double          heat_fraction;     ///< eta of equation (6)
    const double          start_temperature; ///< K
    /// Pressure -K ln(J-bar) from the mean of the element's nodal volume
    /// ratios (Bonet and Burton 1998) instead of the element's own
    /// hypoelastic mean stress: no volumetric locking in plastic flow.
    const bool nodal_pressure;
  };
} // namespace hyfrac

#endif
