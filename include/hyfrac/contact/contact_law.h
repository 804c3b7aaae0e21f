#ifndef hyfrac_contact_contact_law_h
#define hyfrac_contact_contact_law_h

#include <hyfrac/base/lanes.h>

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
   * One template for doubles and for lanes of four contacts
   * (base/lanes.h): each lane does the arithmetic one contact alone would
   * do, so a contact's force does not depend on the lane it is in.
   */
  struct ContactLaw
  {
    double friction      = 0; ///< Coulomb coefficient
    double damping_ratio = 0; ///< zeta of the dashpot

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
    /// @p root_kappa, the step's 1 / dt (@p inverse_dt), the reduced mass
    /// @p mu, the element rate 1 / dt_e, the penalty's gap (< 0), the
    /// segment's unit normal, the slave's velocity relative to the contact
    /// point, and per contact the law's @p damping ratio and @p friction
    /// coefficient. sqrt(k mu) = sqrt(kappa) mu / dt_e: no division or root
    /// but the friction cap's.
    template <typename T>
    static HYFRAC_INLINE Result<T>
                         apply(const double kappa,
                               const double root_kappa,
                               const double inverse_dt,
                               const T      mu,
                               const T      rate,
                               const T      gap,
                               const T (&normal)[3],
                               const T (&v_rel)[3],
                               const T damping,
                               const T friction)
    {
      Result<T> r;
      const T   k  = kappa * mu * rate * rate;
      T         vn = lanes::splat<T>(0.0);
      for (unsigned int d = 0; d < 3; ++d)
        vn += v_rel[d] * normal[d];
      const T fn = -k * gap - 2 * damping * root_kappa * mu * rate * vn;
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
        r.beyond_spring[d] = r.force[d] + k * gap * normal[d];
      }
      r.normal_force = fn;
      r.stiffness    = k;
      return r;
    }
  };
} // namespace hyfrac

#endif
