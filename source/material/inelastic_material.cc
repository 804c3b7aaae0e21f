#include <hyfrac/material/inelastic_material.h>
#include <hyfrac/solid/element_kernel.h>

namespace hyfrac
{
  namespace
  {
    // What the element kernel sees: the deviatoric elastic increment, the
    // per-element update of equation (5) and the Cauchy stress of the
    // stored deviator and pressure.
    struct InelasticLaw
    {
      const InelasticMaterial                 &model;
      PlasticState *const                      plastic;
      HydroState *const                        hydro;
      double *const                            damage;
      std::uint8_t *const                      failed;
      const std::array<unsigned int, 4> *const connectivity;
      const double *const nodal_ratio; ///< null: the element's own J
      /// 4 G / (3 rho0): the squared shear part of the dilatational speed
      /// at J = 1.
      const double shear_speed2;

      template <typename T>
      Sym3T<T>
      increment(const Sym3T<T> &d, const double dt) const
      {
        const double g    = 2.0 * model.elastic.mu * dt;
        const T      mean = (d[0] + d[1] + d[2]) * (1.0 / 3);
        return {{g * (d[0] - mean),
                 g * (d[1] - mean),
                 g * (d[2] - mean),
                 g * d[3],
                 g * d[4],
                 g * d[5]}};
      }

      template <typename T>
      Sym3T<T>
      cauchy(const Sym3T<T> &deviator, const unsigned int first_element) const
      {
        T p{};
        if constexpr (std::is_same_v<T, double>)
          p = hydro[first_element].total_pressure;
        else
          for (unsigned int l = 0; l < internal::n_lanes; ++l)
            p[l] = hydro[first_element + l].total_pressure;
        Sym3T<T> s = deviator;
        for (unsigned int k = 0; k < 3; ++k)
          s[k] -= p;
        return s;
      }

      double
      update_one(Sym3              &stress,
                 const Sym3        &inc,
                 const Sym3        &d,
                 const double       dt,
                 const unsigned int e,
                 const double       J,
                 const double       inverse_length2) const
      {
        using namespace small_matrix;
        const Hypoelastic &elastic      = model.elastic;
        HydroState        &h            = hydro[e];
        const double       rho          = elastic.density / J;
        const double       trace_d      = trace(d);
        double             phi          = damage != nullptr ? damage[e] : 0.0;
        bool               broken       = failed != nullptr && failed[e] != 0;
        Sym3               old_deviator = stress;
        {
          const double mean = trace(old_deviator) / 3;
          for (unsigned int k = 0; k < 3; ++k)
            old_deviator[k] -= mean;
        }

        // The effective deviator: the transported Cauchy deviator undamaged,
        // plus the elastic increment, returned to the yield surface.
        // Brittle limits on the stress of the step's start.
        if (!broken && model.strength.active())
        {
          Sym3 effective = old_deviator;
          for (unsigned int k = 0; k < 6; ++k)
            effective[k] /= 1 - phi;
          broken = model.strength.exceeded(effective, h.pressure);
        }

        Sym3 s{};
        if (!broken)
        {
          const double undamage = 1 / (1 - phi);
          for (unsigned int k = 0; k < 6; ++k)
            s[k] = old_deviator[k] * undamage + inc[k];
          const double mean = trace(s) / 3;
          for (unsigned int k = 0; k < 3; ++k)
            s[k] -= mean;
          if (model.flow)
          {
            const JohnsonCookFlow &flow       = *model.flow;
            double                 total_rate = -1;
            if (flow.total_strain_rate)
            {
              Sym3 dev = d;
              for (unsigned int k = 0; k < 3; ++k)
                dev[k] -= trace_d / 3;
              total_rate = std::sqrt(2.0 / 3 * contract(dev, dev));
            }
            PlasticState &state   = plastic[e];
            const double  eps_old = state.plastic_strain;
            const double  de      = radial_return(flow,
                                            elastic.mu,
                                            dt,
                                            rho,
                                            model.specific_heat,
                                            model.heat_fraction,
                                            s,
                                            state,
                                            total_rate);
            if (model.damage && de > 0)
            {
              // Triaxiality from the pressure of the step's start (the
              // staggered explicit update).
              const JohnsonCookDamage &law = *model.damage;
              const double             vm  = von_mises(s);
              const double rate = total_rate >= 0 ? total_rate : de / dt;
              const double t_star
                = std::clamp((state.temperature - flow.room_temperature)
                               / (flow.melting_temperature
                                  - flow.room_temperature),
                             0.0,
                             1.0);
              const double eps_f
                = law.fracture_strain(vm > 0 ? -h.pressure / vm : 0.0,
                                      rate / flow.reference_rate,
                                      t_star);
              phi    = law.grow(phi, eps_old, de, eps_f);
              broken = phi >= law.critical;
            }
          }
        }
        if (broken)
          s = Sym3{};
        const double intact = 1 - phi;
        for (unsigned int k = 0; k < 6; ++k)
          stress[k] = broken ? 0.0 : intact * s[k];
        if (damage != nullptr)
        {
          damage[e] = broken ? 1.0 : phi;
          failed[e] = broken;
        }

        // Equation (7) with the pressure at both ends of the step (the
        // trapezoidal rule, which the Mie-Grueneisen form makes implicit;
        // one Heun correction settles it to second order):
        //   E_n+1 = E_n + J s : D dt - (q + (p_n + p_n+1) / 2) (J_n+1 - J_n).
        const double           J_eos = nodal_ratio == nullptr
                                         ? J
                                         : 0.25
                                   * (nodal_ratio[connectivity[e][0]]
                                      + nodal_ratio[connectivity[e][1]]
                                      + nodal_ratio[connectivity[e][2]]
                                      + nodal_ratio[connectivity[e][3]]);
        const EquationOfState &eos   = model.eos;
        double                 slope;
        const double           cold = eos.cold_pressure(J_eos, slope);
        const double bulk2  = eos.sound_speed_squared(J_eos, slope, h.pressure);
        const double shear2 = broken ? 0.0 : shear_speed2 * J;
        // Only compression needs the length and the speeds themselves.
        const bool   compressing = trace_d < 0 && model.viscosity.active();
        const double length = compressing ? 1 / std::sqrt(inverse_length2) : 0;
        const double q      = compressing ? model.viscosity.pressure(
                           rho, length, std::sqrt(bulk2 + shear2), trace_d)
                                          : 0.0;
        const auto   acting = [&](const double p)
        { return broken ? std::max(p, 0.0) : (p < 0 ? intact * p : p); };

        Sym3 mid;
        for (unsigned int k = 0; k < 6; ++k)
          mid[k] = 0.5 * (old_deviator[k] + stress[k]);
        const double dJ   = J - h.volume_ratio;
        const double base = h.energy
                            + 0.5 * (J + h.volume_ratio) * dt * contract(mid, d)
                            - q * dJ;
        const double acting_n = h.total_pressure - h.viscous_pressure;
        const double p_guess  = cold + eos.grueneisen * (base - acting_n * dJ);
        const double energy   = base - 0.5 * (acting_n + acting(p_guess)) * dJ;
        const double p        = cold + eos.grueneisen * energy;

        h.energy           = energy;
        h.pressure         = p;
        h.viscous_pressure = q;
        h.total_pressure   = acting(p) + q;
        h.volume_ratio     = J;
        h.viscous_work -= q * dJ;

        // The lumped tetrahedron's critical step is set by the larger of the
        // dilatational speed and twice the bulk speed (see Hypoelastic).
        const double step2 = std::max(bulk2 + shear2, 4 * bulk2);
        if (!compressing)
          return step2 * inverse_length2;
        const double speed
          = model.viscosity.step_speed(length, std::sqrt(step2), trace_d);
        return speed * speed * inverse_length2;
      }

      template <typename T>
      T
      update(Sym3T<T>          &stress,
             const Sym3T<T>    &inc,
             const Sym3T<T>    &d,
             const double       dt,
             const unsigned int first_element,
             const T            volume_ratio,
             const T            inverse_length2) const
      {
        if constexpr (std::is_same_v<T, double>)
          return update_one(
            stress, inc, d, dt, first_element, volume_ratio, inverse_length2);
        else
        {
          T rate2;
          for (unsigned int l = 0; l < internal::n_lanes; ++l)
          {
            Sym3 s, il, dl;
            for (unsigned int k = 0; k < 6; ++k)
            {
              s[k]  = stress[k][l];
              il[k] = inc[k][l];
              dl[k] = d[k][l];
            }
            rate2[l] = update_one(s,
                                  il,
                                  dl,
                                  dt,
                                  first_element + l,
                                  volume_ratio[l],
                                  inverse_length2[l]);
            for (unsigned int k = 0; k < 6; ++k)
              stress[k][l] = s[k];
          }
          return rate2;
        }
      }
    };
  } // namespace

  double
  InelasticMaterial::update_elements(SolidModel        &solid,
                                     const unsigned int begin,
                                     const unsigned int end,
                                     const double       dt) const
  {
    const bool         damaged = damage.has_value();
    const InelasticLaw law{*this,
                           flow ? solid.plastic_state.data() : nullptr,
                           solid.hydro_state.data(),
                           damaged ? solid.damage.data() : nullptr,
                           damaged ? solid.failed.data() : nullptr,
                           solid.connectivity.data(),
                           nodal_pressure ? solid.nodal_volume_ratio.data()
                                          : nullptr,
                           4 * elastic.mu / (3 * elastic.density)};
    return update_element_block(law, solid, begin, end, dt);
  }
} // namespace hyfrac
