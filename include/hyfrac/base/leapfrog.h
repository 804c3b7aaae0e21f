#ifndef hyfrac_base_leapfrog_h
#define hyfrac_base_leapfrog_h

namespace hyfrac
{
  /**
   * The kinetic energy and momentum the leapfrog keeps, of one degree of
   * freedom at step n: mass @p m (and its inverse, 0 for a node out of the
   * mesh), the velocity v_{n-1/2} @p v_old, the force f_n, the step
   * dt_before from t_{n-1} to t_n and dt_after from t_n to t_{n+1}.
   *
   * With v_n = v_{n-1/2} + dt_before f_n / (2 m), the energy is
   * m v_n^2 / 2 - dt_before dt_after f_n^2 / (8 m). Over a step of length
   * dt from n to n+1, m (v_{n+1}^2 - v_n^2) / 2 is exactly the trapezoidal
   * work (f_n + f_{n+1}) . (x_{n+1} - x_n) / 2 plus
   * dt^2 (f_{n+1}^2 - f_n^2) / (8 m), which the second term takes out: the
   * sum is conserved for a linear system at a constant step (where it is
   * v_{n-1/2} m v_{n+1/2} / 2, and the high modes near the stability limit
   * do not show as an error), and when the step changes it is off by
   * dt (dt' - dt) f^2 / (8 m), the integrator's own error. The energy of
   * the midpoint velocities v_{n-1/2} m v_{n+1/2} / 2 would instead be off
   * by (dt_after - dt_before) v_n f_n / 4, first order in the change: a
   * failure that lets the step grow by half while the body brakes would
   * show as a loss of a fraction of a per cent.
   */
  struct Leapfrog
  {
    double dt_before;
    double dt_after;

    double
    kinetic_energy(const double m,
                   const double inverse_m,
                   const double v_old,
                   const double f) const
    {
      return 0.5 * m * v_old * v_old + 0.5 * dt_before * v_old * f
             + 0.125 * dt_before * (dt_before - dt_after) * f * f * inverse_m;
    }

    /// m v_n.
    double
    momentum(const double m, const double v_old, const double f) const
    {
      return m * v_old + 0.5 * dt_before * f;
    }
  };
} // namespace hyfrac

#endif
