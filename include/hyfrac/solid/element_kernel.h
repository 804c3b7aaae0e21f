#ifndef hyfrac_solid_element_kernel_h
#define hyfrac_solid_element_kernel_h

#include <hyfrac/base/small_matrix.h>
#include <hyfrac/solid/solid_model.h>

#include <deal.II/base/parallel.h>

#include <algorithm>
#include <limits>
#include <vector>

namespace hyfrac
{
  /**
   * The element loop of the explicit step, shared by every material law:
   * kinematics of the linear tetrahedron, the objective (Truesdell) stress
   * transport, the law's material increment, the stress work, the nodal
   * forces and the element's stable time step.
   *
   * Notation: the nodes are at x_n (current), they came from
   * x_{n-1} = x_n - dt v with the mid-step velocity v; h = grad_{x_n} v is
   * constant over the tetrahedron. The incremental deformation gradient is
   * f = dx_n/dx_{n-1} = (I - dt h)^-1, and the velocity gradient in the
   * mid-step configuration is l = h P with P = (I - dt/2 h)^-1. The
   * Truesdell rate integrates as a push-forward of the convected stress
   * (second-order accurate, the midpoint rule on the material increment):
   *
   *   sigma_n = det(f)^-1 f sigma_{n-1} f^T + det(P)^-1 P Dsigma P^T,
   *   Dsigma  = the law's increment at D = sym(l) over dt.
   *
   * A rigid rotation gives f = R and a skew l (the Cayley transform of R),
   * so the stress rotates exactly; in simple shear the convected rate is
   * linear in time and the midpoint rule is exact.
   *
   * Law must provide increment(D, dt) and current_wave_speed(V / V0).
   */
  template <class Law>
  double
  update_element_block(const Law         &law,
                       SolidModel        &solid,
                       const unsigned int begin,
                       const unsigned int end,
                       const double       dt)
  {
    using namespace small_matrix;
    constexpr unsigned int chunk_size = 512;
    const unsigned int     n_chunks   = (end - begin + chunk_size - 1) / chunk_size;
    std::vector<double>       chunk_dt(n_chunks);
    std::vector<unsigned int> chunk_failure(n_chunks,
                                            dealii::numbers::invalid_unsigned_int);

    const double *const x = solid.position.begin();
    const double *const v = solid.velocity.begin();

    const auto work = [&](const unsigned int c_begin, const unsigned int c_end) {
      for (unsigned int c = c_begin; c < c_end; ++c)
        {
          double min_dt = std::numeric_limits<double>::max();
          const unsigned int e_end = std::min(end, begin + (c + 1) * chunk_size);
          for (unsigned int e = begin + c * chunk_size; e < e_end; ++e)
            {
              const auto  &node = solid.connectivity[e];
              const double *x0  = x + 3 * node[0];
              const double *v0  = v + 3 * node[0];
              // Edge matrix (columns x_b - x_0) and velocity differences.
              Mat3 edges, dv;
              for (unsigned int b = 0; b < 3; ++b)
                {
                  const double *xb = x + 3 * node[b + 1];
                  const double *vb = v + 3 * node[b + 1];
                  for (unsigned int i = 0; i < 3; ++i)
                    {
                      edges[3 * i + b] = xb[i] - x0[i];
                      dv[3 * i + b]    = vb[i] - v0[i];
                    }
                }
              double     det_edges;
              const Mat3 grad = inverse(edges, det_edges); // row b: grad N_{b+1}
              const double volume = det_edges / 6.0;
              solid.volume[e]     = volume;
              if (!(volume > 0) || !std::isfinite(volume))
                {
                  chunk_failure[c] = std::min(chunk_failure[c], e);
                  continue;
                }

              const Mat3 h = multiply(dv, grad);
              Mat3       a, b;
              for (unsigned int k = 0; k < 9; ++k)
                {
                  a[k] = -dt * h[k];
                  b[k] = -0.5 * dt * h[k];
                }
              for (unsigned int k = 0; k < 9; k += 4)
                {
                  a[k] += 1.0;
                  b[k] += 1.0;
                }
              double     det_a, det_b;
              const Mat3 f = inverse(a, det_a);
              const Mat3 p = inverse(b, det_b);
              const Mat3 l = multiply(h, p);
              const Sym3 d = {{l[0], l[4], l[8], 0.5 * (l[1] + l[3]),
                               0.5 * (l[5] + l[7]), 0.5 * (l[2] + l[6])}};

              const Sym3 old_stress = solid.stress[e];
              Sym3       stress     = push_forward(f, old_stress, det_a);
              const Sym3 inc =
                push_forward(p, law.increment(d, dt), det_b);
              for (unsigned int k = 0; k < 6; ++k)
                stress[k] += inc[k];
              solid.stress[e] = stress;

              Sym3 mid_stress;
              for (unsigned int k = 0; k < 6; ++k)
                mid_stress[k] = 0.5 * (old_stress[k] + stress[k]);
              solid.stress_work[e] +=
                dt * volume * det_b * contract(mid_stress, d);

              // Nodal forces -V sigma grad N_a; grad N_0 = -sum of the others.
              double *force = &solid.element_force[12 * e];
              for (unsigned int i = 0; i < 3; ++i)
                force[i] = 0;
              for (unsigned int a_ = 0; a_ < 3; ++a_)
                {
                  const double *g = &grad[3 * a_];
                  const double  fx =
                    -volume * (stress[0] * g[0] + stress[3] * g[1] + stress[5] * g[2]);
                  const double fy =
                    -volume * (stress[3] * g[0] + stress[1] * g[1] + stress[4] * g[2]);
                  const double fz =
                    -volume * (stress[5] * g[0] + stress[4] * g[1] + stress[2] * g[2]);
                  force[3 * (a_ + 1) + 0] = fx;
                  force[3 * (a_ + 1) + 1] = fy;
                  force[3 * (a_ + 1) + 2] = fz;
                  force[0] -= fx;
                  force[1] -= fy;
                  force[2] -= fz;
                }

              // Smallest altitude 3 V / (largest face area); the face
              // opposite node 0 uses the edges from node 1.
              const auto area2 = [](const double *p, const double *q) {
                const double cx = p[1] * q[2] - p[2] * q[1];
                const double cy = p[2] * q[0] - p[0] * q[2];
                const double cz = p[0] * q[1] - p[1] * q[0];
                return cx * cx + cy * cy + cz * cz;
              };
              const double e1[3] = {edges[0], edges[3], edges[6]};
              const double e2[3] = {edges[1], edges[4], edges[7]};
              const double e3[3] = {edges[2], edges[5], edges[8]};
              const double e12[3] = {e2[0] - e1[0], e2[1] - e1[1], e2[2] - e1[2]};
              const double e13[3] = {e3[0] - e1[0], e3[1] - e1[1], e3[2] - e1[2]};
              const double max_area2 =
                std::max(std::max(area2(e1, e2), area2(e2, e3)),
                         std::max(area2(e1, e3), area2(e12, e13)));
              // altitude = 3 V / (|cross| / 2) = det / |cross|
              const double altitude = det_edges / std::sqrt(max_area2);
              const double speed =
                law.current_wave_speed(volume / solid.reference_volume[e]);
              const double element_dt = altitude / speed;
              if (!(element_dt > 0) || !std::isfinite(stress[0] + stress[1] +
                                                      stress[2] + stress[3] +
                                                      stress[4] + stress[5]))
                chunk_failure[c] = std::min(chunk_failure[c], e);
              min_dt = std::min(min_dt, element_dt);
            }
          chunk_dt[c] = min_dt;
        }
    };
    dealii::parallel::apply_to_subranges(0U, n_chunks, work, 1);

    const auto failed =
      std::min_element(chunk_failure.begin(), chunk_failure.end());
    if (failed != chunk_failure.end() &&
        *failed != dealii::numbers::invalid_unsigned_int)
      {
        solid.failure.element = *failed;
        solid.failure.volume  = solid.volume[*failed];
        return -1;
      }
    return n_chunks == 0 ?
             std::numeric_limits<double>::max() :
             *std::min_element(chunk_dt.begin(), chunk_dt.end());
  }
} // namespace hyfrac

#endif
