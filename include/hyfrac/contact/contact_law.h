#ifndef hyfrac_contact_contact_law_h
#define hyfrac_contact_contact_law_h

#include <hyfrac/base/lanes.h>
#include <hyfrac/base/penalty_onset.h>

namespace hyfrac
{
  /**
   * The contact law between a slave and a master segment (equation 4 of the
   * paper, with a dashpot and friction): a normal penalty spring
   * k = kappa mu / dt_e^2, with mu the reduced mass of the slave and the
   * contact point and dt_e the stable step of the segment's element (its
   * smallest altitude over its wave speed), so that omega dt <= sqrt(kappa)
   * whatever the mesh and the explicit step stays stable; a dashpot
   * 2 zeta sqrt(k mu) for a chosen restitution (zeta from
   * restitution_damping_ratio(), as the ground's), which may pull while the
   * slave is inside (the exact restitution of a spring-dashpot); and
   * Coulomb friction, the force that stops the relative sliding in one step
   * (mu v_t / dt), capped at the friction coefficient times the normal
   * force.
   *
   * Or, for impacts at km/s (Contact/Normal law = constraint), the normal
   * force that takes out a fraction c of the depth the slave would reach
   * by the end of the step at its present relative velocity, gap + dt
   * v_n: c mu / dt^2 times that depth, never pulling. It is a spring
   * c mu / dt^2 with a dashpot c mu / dt, stiff as the step allows and
   * damped so that it stays stable (the dashpot's c dt / mu = c < 2): the
   * shock pressure of a plate impact at 2 km/s takes a few micrometres of
   * depth, where the penalty needs cells. It stores no energy: all its work
   * is dissipated (booked with the friction's), the first touch of an
   * impact being perfectly plastic between the slave and the contact
   * point, as at the mid-plane of the one-body problem.
   *
   * One template for doubles and for lanes of four contacts
   * (base/lanes.h): each lane does the arithmetic one contact alone would
   * do, so a contact's force does not depend on the lane it is in.
   */
  struct ContactLaw
  {

    double friction      = 0; ///< Coulomb coefficient
    double damping_ratio = 0; ///< zeta of the dashpot
    /// c of the constraint law for each contact (0: the penalty spring).
    double constraint = 0;

    /// What the law gives for one contact (or a lane of each).
    template <typename T>
    struct Result
    {
      T force[3];         ///< on the slave
      T beyond_spring[3]; ///< the force less the spring's (friction, dashpot)
      T normal_force;
      T stiffness; ///< k
    };

    /// The law for the penalty factor @p kappa and its root
    /// @p root_kappa, the step's 1 / dt (@p inverse_dt), the constraint's
    /// 1 / dt (@p inverse_step, of a step that the end time does not
    /// shorten), the reduced mass @p mu, the element rate 1 / dt_e, the
    /// penalty's gap (< 0), the segment's unit normal, the slave's velocity
    /// relative to the contact point, and per contact the law's @p damping
    /// ratio, @p friction coefficient and @p constraint (0 for the
    /// penalty), and whether the slave is a @p particle (1; 0 for a node),
    /// whose spring takes the crossing's share (penalty_onset_share()).
    /// sqrt(k mu) = sqrt(kappa) mu / dt_e: no division or root but the
    /// friction cap's and the crossing's.
    template <typename T>
    static HYFRAC_INLINE Result<T>
                         apply(const double kappa,
                               const double root_kappa,
                               const double inverse_dt,
                               const double inverse_step,
                               const T      mu,
                               const T      rate,
                               const T      gap,
                               const T (&normal)[3],
                               const T (&v_rel)[3],
                               const T damping,
                               const T friction,
                               const T constraint,
                               const T particle)
    {
      Result<T> r;
      T         vn = lanes::splat<T>(0.0);
      for (unsigned int d = 0; d < 3; ++d)
        vn += v_rel[d] * normal[d];
      const auto constrained = constraint > 0;
      // The constraint's depth at the end of the step (<= 0) and its
      // stiffness; the penalty's spring.
      const T reached
        = lanes::min<T>(gap + vn * (1 / inverse_step), lanes::splat<T>(0.0));
      const T k = constrained ? lanes::splat<T>(0.0) : kappa * mu * rate * rate;
      // c / mu of the dashpot.
      const T damping_rate = 2 * damping * root_kappa * rate;
      // The crossing's share for a free slave (a particle).
      const T share  = penalty_onset_share(gap,
                                          vn,
                                          1 / inverse_dt,
                                          kappa * rate * rate,
                                          damping_rate,
                                          lanes::splat<T>(0.0));
      const T spring = -k * gap * (particle > 0 ? share : lanes::splat<T>(1.0));
      const T fn     = constrained ? -constraint * mu
                                   * (inverse_step * inverse_step) * reached
                                   : spring - damping_rate * mu * vn;
      T       ft[3], t2 = lanes::splat<T>(0.0);
      const T stopping = -mu * inverse_dt;
      for (unsigned int d = 0; d < 3; ++d)
      {
        ft[d] = stopping * (v_rel[d] - vn * normal[d]);
        t2 += ft[d] * ft[d];
      }
      const T    limit = friction * (fn < 0 ? lanes::splat<T>(0.0) : fn);
      const auto slip  = t2 > limit * limit;
      const T    scale = limit / lanes::sqrt(t2);
      for (unsigned int d = 0; d < 3; ++d)
      {
        r.force[d]         = fn * normal[d] + (slip ? ft[d] * scale : ft[d]);
        r.beyond_spring[d] = r.force[d] - spring * normal[d];
      }
      r.normal_force = fn;
      r.stiffness    = k;
      return r;
    }
  };
} // namespace hyfrac

#endif
