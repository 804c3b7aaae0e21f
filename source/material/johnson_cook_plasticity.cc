#include <hyfrac/material/johnson_cook_plasticity.h>
#include <hyfrac/solid/element_kernel.h>

namespace hyfrac
{
  namespace
  {
    // What the element kernel sees: the elastic law's increment and wave
    // speed, and a plastic correction of the trial stress per element.
    struct PlasticLaw
    {
      const JohnsonCookPlasticity             &model;
      PlasticState *const                      state;
      const std::array<unsigned int, 4> *const connectivity;
      const double *const nodal_ratio; ///< null: the element's own pressure

      template <typename T>
      Sym3T<T>
      increment(const Sym3T<T> &d, const double dt) const
      {
        return model.elastic.increment<T>(d, dt);
      }

      template <typename T>
      T
      wave_speed_squared(const T volume_ratio) const
      {
        return model.elastic.wave_speed_squared<T>(volume_ratio);
      }

      void
      correct_one(Sym3              &stress,
                  const Sym3        &d,
                  const double       dt,
                  const unsigned int element,
                  const double       volume_ratio) const
      {
        double total_rate = -1;
        if (model.flow.total_strain_rate)
        {
          Sym3         dev  = d;
          const double mean = small_matrix::trace(d) / 3;
          for (unsigned int k = 0; k < 3; ++k)
            dev[k] -= mean;
          total_rate = std::sqrt(2.0 / 3 * small_matrix::contract(dev, dev));
        }
        radial_return(model.flow,
                      model.elastic.mu,
                      dt,
                      model.elastic.density / volume_ratio,
                      model.specific_heat,
                      model.heat_fraction,
                      stress,
                      state[element],
                      total_rate);
        if (nodal_ratio != nullptr)
        {
          // The deviator stays; the mean stress is K ln(J-bar), J-bar the
          // mean of the element's nodal volume ratios.
          const auto  &nodes = connectivity[element];
          const double j_bar
            = 0.25
              * (nodal_ratio[nodes[0]] + nodal_ratio[nodes[1]]
                 + nodal_ratio[nodes[2]] + nodal_ratio[nodes[3]]);
          const double bulk = model.elastic.lambda + 2 * model.elastic.mu / 3;
          const double shift
            = bulk * std::log(j_bar) - small_matrix::trace(stress) / 3;
          for (unsigned int k = 0; k < 3; ++k)
            stress[k] += shift;
        }
      }

      template <typename T>
      void
      correct(Sym3T<T>          &stress,
              const Sym3T<T>    &d,
              const double       dt,
              const unsigned int first_element,
              const T            volume_ratio) const
      {
        if constexpr (std::is_same_v<T, double>)
          correct_one(stress, d, dt, first_element, volume_ratio);
        else
          for (unsigned int l = 0; l < internal::n_lanes; ++l)
          {
            Sym3 s, dl;
            for (unsigned int k = 0; k < 6; ++k)
            {
              s[k]  = stress[k][l];
              dl[k] = d[k][l];
            }
            correct_one(s, dl, dt, first_element + l, volume_ratio[l]);
            for (unsigned int k = 0; k < 6; ++k)
              stress[k][l] = s[k];
          }
      }
    };
  } // namespace

  JohnsonCookPlasticity::JohnsonCookPlasticity(const Hypoelastic     &elastic,
                                               const JohnsonCookFlow &flow,
                                               const double specific_heat,
                                               const double heat_fraction,
                                               const double initial_temperature,
                                               const bool   nodal_pressure)
      : elastic(elastic)
      , flow(flow)
      , specific_heat(specific_heat)
      , heat_fraction(heat_fraction)
      , start_temperature(initial_temperature)
      , nodal_pressure(nodal_pressure)
  {
  }

  double
  JohnsonCookPlasticity::update_elements(SolidModel        &solid,
                                         const unsigned int begin,
                                         const unsigned int end,
                                         const double       dt) const
  {
    const PlasticLaw law{*this,
                         solid.plastic_state.data(),
                         solid.connectivity.data(),
                         nodal_pressure ? solid.nodal_volume_ratio.data()
                                        : nullptr};
    return update_element_block(law, solid, begin, end, dt);
  }
} // namespace hyfrac
