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
   *
   * evaluated through adjugates so that the element needs two divisions
   * and no square root;
   *   Dsigma  = the law's increment at D = sym(l) over dt.
   *
   * A rigid rotation gives f = R and a skew l (the Cayley transform of R),
   * so the stress rotates exactly; in simple shear the convected rate is
   * linear in time and the midpoint rule is exact.
   *
   * Law must provide increment(D, dt) and wave_speed_squared(V / V0), the
   * square of the speed that sets the stable step L / c (L the smallest
   * altitude).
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
    // Raw pointers: the element loop must not re-read the vectors' members.
    const std::array<unsigned int, 4> *const connectivity =
      solid.connectivity.data();
    Sym3 *const         stresses     = solid.stress.data();
    double *const       volumes      = solid.volume.data();
    double *const       stress_work  = solid.stress_work.data();
    double *const       forces       = solid.element_force.data();
    const double *const inverse_reference_volume =
      solid.inverse_reference_volume.data();

    const auto work = [&](const unsigned int c_begin, const unsigned int c_end) {
      for (unsigned int c = c_begin; c < c_end; ++c)
        {
          double max_rate2 = 0;
          const unsigned int e_end = std::min(end, begin + (c + 1) * chunk_size);
          for (unsigned int e = begin + c * chunk_size; e < e_end; ++e)
            {
              const auto  &node = connectivity[e];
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
              // adj(E) / det(E) = E^-1: row b of the adjugate is det(E)
              // grad N_{b+1}, and |grad N_a| = 1 / (altitude from node a).
              double     det_edges;
              const Mat3 cof    = adjugate(edges, det_edges);
              const double volume = det_edges / 6.0;
              volumes[e]          = volume;
              const double inv_det = 1.0 / det_edges;
              if (!(volume > 0) || !std::isfinite(inv_det))
                {
                  chunk_failure[c] = std::min(chunk_failure[c], e);
                  continue;
                }

              // h = H / det(E) with H = dv adj(E); the scale goes into the
              // coefficients below, so the division overlaps the products.
              const Mat3 hh = multiply(dv, cof);

              // (I - c h)^-1 = (I + c (h - t1 I) + c^2 adj(h)) / det(I - c h),
              // det(I - c h) = 1 - c t1 + c^2 t2 - c^3 t3 with the invariants
              // t1, t2, t3 of h: both incremental inverses from one adjugate.
              // With h = H / det(E): c h = (c / det(E)) H, the same forms in H.
              double     t3;
              const Mat3 adj_h = adjugate(hh, t3);
              const double t1  = hh[0] + hh[4] + hh[8];
              const double t2  = adj_h[0] + adj_h[4] + adj_h[8];
              const double ca = dt * inv_det, cb = 0.5 * dt * inv_det;
              Mat3         adj_a, adj_b;
              for (unsigned int k = 0; k < 9; ++k)
                {
                  const double shifted = hh[k] - (k % 4 == 0 ? t1 : 0.0);
                  const double id      = k % 4 == 0 ? 1.0 : 0.0;
                  adj_a[k] = id + ca * (shifted + ca * adj_h[k]);
                  adj_b[k] = id + cb * (shifted + cb * adj_h[k]);
                }
              const double det_a = 1 - ca * (t1 - ca * (t2 - ca * t3));
              const double det_b = 1 - cb * (t1 - cb * (t2 - cb * t3));
              const double inv_ab    = 1.0 / (det_a * det_b);
              const double inv_det_a = det_b * inv_ab;
              const double inv_det_b = det_a * inv_ab;
              // l = h P = (h + cb adj(h) + (cb^2 t3 - cb t2) I) / det_b, since
              // h adj(h) = t3 I and h^2 - t1 h = adj(h) - t2 I.
              const double diag = cb * (cb * t3 - t2);
              const double sl   = inv_det * inv_det_b;
              Sym3         d;
              d[0] = (hh[0] + cb * adj_h[0] + diag) * sl;
              d[1] = (hh[4] + cb * adj_h[4] + diag) * sl;
              d[2] = (hh[8] + cb * adj_h[8] + diag) * sl;
              d[3] = 0.5 * (hh[1] + hh[3] + cb * (adj_h[1] + adj_h[3])) * sl;
              d[4] = 0.5 * (hh[5] + hh[7] + cb * (adj_h[5] + adj_h[7])) * sl;
              d[5] = 0.5 * (hh[2] + hh[6] + cb * (adj_h[2] + adj_h[6])) * sl;

              // f s f^T / det(f) = adj(A) s adj(A)^T / det(A), and
              // P s P^T / det(P) = adj(B) s adj(B)^T / det(B).
              const Sym3 old_stress = stresses[e];
              Sym3 stress = push_forward(adj_a, old_stress, inv_det_a);
              const Sym3 inc =
                push_forward(adj_b, law.increment(d, dt), inv_det_b);
              for (unsigned int k = 0; k < 6; ++k)
                stress[k] += inc[k];
              stresses[e] = stress;

              Sym3 mid_stress;
              for (unsigned int k = 0; k < 6; ++k)
                mid_stress[k] = 0.5 * (old_stress[k] + stress[k]);
              stress_work[e] +=
                dt * volume * det_b * contract(mid_stress, d);

              // Nodal forces -V sigma grad N_a = -sigma cof_a / 6 (row a - 1
              // of the adjugate); node 0 balances the others.
              double *force = forces + 12 * e;
              double  f0[3] = {0, 0, 0};
              double  max_cof2 = 0, c0[3] = {0, 0, 0};
              Sym3    s6;
              for (unsigned int k = 0; k < 6; ++k)
                s6[k] = stress[k] * (-1.0 / 6);
              for (unsigned int a_ = 0; a_ < 3; ++a_)
                {
                  const double *g  = &cof[3 * a_];
                  const double  fx = s6[0] * g[0] + s6[3] * g[1] + s6[5] * g[2];
                  const double  fy = s6[3] * g[0] + s6[1] * g[1] + s6[4] * g[2];
                  const double  fz = s6[5] * g[0] + s6[4] * g[1] + s6[2] * g[2];
                  force[3 * (a_ + 1) + 0] = fx;
                  force[3 * (a_ + 1) + 1] = fy;
                  force[3 * (a_ + 1) + 2] = fz;
                  f0[0] -= fx;
                  f0[1] -= fy;
                  f0[2] -= fz;
                  max_cof2 = std::max(max_cof2,
                                      g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
                  for (unsigned int i = 0; i < 3; ++i)
                    c0[i] -= g[i];
                }
              force[0] = f0[0];
              force[1] = f0[1];
              force[2] = f0[2];
              max_cof2 =
                std::max(max_cof2, c0[0] * c0[0] + c0[1] * c0[1] + c0[2] * c0[2]);

              // (c / smallest altitude)^2 = c^2 max_a |grad N_a|^2.
              const double rate2 = law.wave_speed_squared(
                                     volume * inverse_reference_volume[e]) *
                                   max_cof2 * inv_det * inv_det;
              if (!std::isfinite(rate2 + stress[0] + stress[1] + stress[2] +
                                 stress[3] + stress[4] + stress[5]))
                chunk_failure[c] = std::min(chunk_failure[c], e);
              max_rate2 = std::max(max_rate2, rate2);
            }
          chunk_dt[c] = max_rate2 > 0 ? 1.0 / std::sqrt(max_rate2) :
                                         std::numeric_limits<double>::max();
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
