#ifndef hyfrac_base_penalty_onset_h
#define hyfrac_base_penalty_onset_h

#include <cstdlib>
#include <hyfrac/base/lanes.h>

namespace hyfrac
{
  /**
   * The share of the spring k g that a penalty spring of depth g = -@p gap
   * pushes with in a step in which the slave, at the relative normal
   * velocity @p vn (< 0 inwards), crosses the plane: step @p dt, the
   * spring's k / mu (@p omega2, 1/s^2), the dashpot's c / mu
   * (@p damping_rate, 1/s) and the other forces' acceleration of the
   * slave out along the normal (@p pushed_out, m/s^2).
   *
   * The leapfrog charges a force f_n with the work (f_{n-1} + f_n) / 2
   * over the step from n-1 to n. A spring that starts at depth g after a
   * step that started in front of the plane takes k g^2 / 2 of energy but
   * is charged k g (g + (1 - s) u dt) / 2, with u dt = |vn| dt the step's
   * motion and s = g / (u dt) < 1: the integrator loses
   * k g (1 - s) u dt / 2, on average (omega dt)^2 / 6 of the normal
   * kinetic energy, and gains the like on the way out. A spring-dashpot
   * that should bounce at e of the impact speed loses
   * (1 - e^2) (omega dt)^2 / 6 of the energy (1 % at the default penalty
   * factor).
   *
   * The share phi that makes the two steps either side of n charge
   * exactly the spring's energy: with the next step's motion d' = r u dt
   * less (in) or plus (out) f dt^2 / mu, where the dashpot and the other
   * forces make r = 1 - c dt / mu -+ a dt / u, f (u dt + d') = k g (g + d')
   * on the way in and k g (g + u dt) on the way out: a quadratic in
   * phi = f / (k g) with q = (omega dt)^2,
   * q s phi^2 - (1 + r + q s) phi + s + r = 0 in (its smaller root) and
   * q s phi^2 + (1 + r) phi - (s + 1) = 0 out, where the slave leaves
   * within the step if g < r u dt. Where it does not cross, phi = 1 (the
   * in-root is 1 at s = 1), and where the other forces turn the motion
   * within the step (r outside [1/4, 4]) too. The error left is of the
   * order of the change of the forces in a step. It is for free slaves
   * (debris particles): a node's element pushes it as hard as the spring
   * by forces not summed over the ranks yet, and a node keeps phi = 1
   * (ContactLaw, Ground::Points::free).
   */
  template <typename T>
  HYFRAC_INLINE T
  penalty_onset_share(const T      gap,
                      const T      vn,
                      const double dt,
                      const T      omega2,
                      const T      damping_rate,
                      const T      pushed_out)
  {
    const T    depth  = -gap;
    const auto in     = vn < 0;
    const T    motion = (in ? -vn : vn) * dt;
    // Only where motion > 0 can the slave cross: no division by 0.
    const T    step_motion = motion > 0 ? motion : lanes::splat<T>(1.0);
    const T    pushed      = pushed_out * (dt * dt) / step_motion;
    const T    r           = 1 - damping_rate * dt + (in ? -pushed : pushed);
    const auto crosses
      = (in ? depth < motion : depth < r * motion) & (r >= 0.25) & (r <= 4);
    const T s  = depth / step_motion;
    const T qs = omega2 * (dt * dt) * s;
    // Both roots in the cancellation-free form 2 c / (b + sqrt(b^2 - 4 a c)).
    const T b    = in ? 1 + r + qs : 1 + r;
    const T c    = in ? s + r : s + 1;
    const T disc = in ? b * b - 4 * qs * c : b * b + 4 * qs * c;
    const T share
      = 2 * c / (b + lanes::sqrt(disc > 0 ? disc : lanes::splat<T>(0.0)));
    return crosses ? share : lanes::splat<T>(1.0);
  }
} // namespace hyfrac

#endif
