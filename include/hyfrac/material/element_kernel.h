#ifndef hyfrac_material_element_kernel_h
#define hyfrac_material_element_kernel_h

#include <algorithm>
#include <deal.II/base/parallel.h>
#include <hyfrac/base/lanes.h>
#include <hyfrac/base/small_matrix.h>
#include <hyfrac/material/element_arrays.h>
#include <limits>
#include <vector>

/**
 * @file
 * The element loop of the explicit step, shared by every material law:
 * kinematics of the linear tetrahedron, the objective (Truesdell) stress
 * transport, the law's material increment, the stress work, the nodal forces
 * and the element's stable time step.
 *
 * Notation: the nodes are at x_n (current), they came from
 * x_{n-1} = x_n - dt v with the mid-step velocity v; h = grad_{x_n} v is
 * constant over the tetrahedron. The incremental deformation gradient is
 * f = dx_n/dx_{n-1} = (I - dt h)^-1, and the velocity gradient in the
 * mid-step configuration is l = h P with P = (I - dt/2 h)^-1. The Truesdell
 * rate integrates as a push-forward of the convected stress (second-order
 * accurate, the midpoint rule on the material increment):
 *
 *   sigma_n = det(f)^-1 f sigma_{n-1} f^T + det(P)^-1 P Dsigma P^T,
 *   Dsigma  = the law's increment at D = sym(l) over dt.
 *
 * A rigid rotation gives f = R and a skew l (the Cayley transform of R), so
 * the stress rotates exactly; in simple shear the convected rate is linear
 * in time and the midpoint rule is exact.
 *
 * The law decides what the stored stress is: the Cauchy stress for the
 * hypoelastic law; the Cauchy deviator for the inelastic material, whose
 * pressure comes from an equation of state and is not transported (equation
 * 5 of the paper applies the Truesdell rate to the deviator only). Its
 * update() finishes the stored stress from the transported one and the
 * increment (return mapping, pressure, damage) and gives the element's
 * squared stable-step rate; cauchy() gives the stress the forces use.
 *
 * Everything is evaluated through adjugates, so an element needs two
 * divisions and no square root, and four elements go through the loop at
 * a time, one per vector lane.
 */

namespace hyfrac
{
  namespace internal
  {
    using lanes::Lanes;
    using lanes::n_lanes;

    /**
     * The arithmetic of one element (T = double) or of one element per lane
     * (T = Lanes): from the edge matrix and velocity differences to the new
     * stress, its work, the nodal forces, the volume and (c / smallest
     * altitude)^2. The same code for both, so a lane computes what the
     * scalar path would.
     */
    template <typename T, class Law>
    HYFRAC_INLINE void
    element_update(const Law         &law,
                   const double       dt,
                   const Mat3T<T>    &edges,
                   const Mat3T<T>    &dv,
                   const T            inverse_reference_volume,
                   const unsigned int first_element,
                   Sym3T<T>          &stress,
                   T                 &work,
                   T (&force)[12],
                   T &volume,
                   T &rate2)
    {
      using namespace small_matrix;
      // adj(E) / det(E) = E^-1: row b of the adjugate is det(E) grad N_{b+1},
      // and |grad N_a| = 1 / (altitude from node a).
      T              det_edges;
      const Mat3T<T> cof = adjugate(edges, det_edges);
      volume             = det_edges * (1.0 / 6);
      const T inv_det    = 1.0 / det_edges;

      // h = H / det(E) with H = dv adj(E); the scale goes into the
      // coefficients below, so the division overlaps the products.
      const Mat3T<T> hh = multiply(dv, cof);

      // (I - c h)^-1 = (I + c (h - t1 I) + c^2 adj(h)) / det(I - c h),
      // det(I - c h) = 1 - c t1 + c^2 t2 - c^3 t3 with the invariants t1, t2,
      // t3 of h: both incremental inverses from one adjugate. With
      // h = H / det(E): c h = (c / det(E)) H, the same forms in H.
      T              t3;
      const Mat3T<T> adj_h = adjugate(hh, t3);
      const T        t1    = hh[0] + hh[4] + hh[8];
      const T        t2    = adj_h[0] + adj_h[4] + adj_h[8];
      const T        ca = dt * inv_det, cb = (0.5 * dt) * inv_det;
      Mat3T<T>       adj_a, adj_b;
      for (unsigned int k = 0; k < 9; ++k)
      {
        const bool   on_diagonal = k % 4 == 0;
        const T      shifted     = on_diagonal ? hh[k] - t1 : hh[k];
        const double id          = on_diagonal ? 1.0 : 0.0;
        adj_a[k]                 = id + ca * (shifted + ca * adj_h[k]);
        adj_b[k]                 = id + cb * (shifted + cb * adj_h[k]);
      }
      const T det_a     = 1.0 - ca * (t1 - ca * (t2 - ca * t3));
      const T det_b     = 1.0 - cb * (t1 - cb * (t2 - cb * t3));
      const T inv_ab    = 1.0 / (det_a * det_b);
      const T inv_det_a = det_b * inv_ab;
      const T inv_det_b = det_a * inv_ab;
      // l = h P = (h + cb adj(h) + (cb^2 t3 - cb t2) I) / det_b, since
      // h adj(h) = t3 I and h^2 - t1 h = adj(h) - t2 I.
      const T  diag = cb * (cb * t3 - t2);
      const T  sl   = inv_det * inv_det_b;
      Sym3T<T> d;
      d[0] = (hh[0] + cb * adj_h[0] + diag) * sl;
      d[1] = (hh[4] + cb * adj_h[4] + diag) * sl;
      d[2] = (hh[8] + cb * adj_h[8] + diag) * sl;
      d[3] = 0.5 * (hh[1] + hh[3] + cb * (adj_h[1] + adj_h[3])) * sl;
      d[4] = 0.5 * (hh[5] + hh[7] + cb * (adj_h[5] + adj_h[7])) * sl;
      d[5] = 0.5 * (hh[2] + hh[6] + cb * (adj_h[2] + adj_h[6])) * sl;

      // (c / smallest altitude)^2 = c^2 max_a |grad N_a|^2, |grad N_a|^2
      // the squared rows of the adjugate over det(E)^2; node 0's is minus
      // their sum.
      T max_cof2 = T{};
      {
        T c0[3] = {T{}, T{}, T{}};
        for (unsigned int a = 0; a < 3; ++a)
        {
          const T *g = &cof[3 * a];
          max_cof2 = maximum(max_cof2, g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
          for (unsigned int i = 0; i < 3; ++i)
            c0[i] -= g[i];
        }
        max_cof2
          = maximum(max_cof2, c0[0] * c0[0] + c0[1] * c0[1] + c0[2] * c0[2]);
      }
      const T inverse_length2 = max_cof2 * inv_det * inv_det;

      // f s f^T / det(f) = adj(A) s adj(A)^T / det(A), and
      // P s P^T / det(P) = adj(B) s adj(B)^T / det(B). The law turns the
      // transported stored stress and the increment into the new stored
      // stress; forces and work use the Cauchy stress it stands for.
      const Sym3T<T> old_cauchy = law.template cauchy<T>(stress, first_element);
      const auto     was_intact = law.template intact<T>(first_element);
      stress                    = push_forward(adj_a, stress, inv_det_a);
      const Sym3T<T> inc
        = push_forward(adj_b, law.template increment<T>(d, dt), inv_det_b);
      rate2                     = law.template update<T>(stress,
                                     inc,
                                     d,
                                     dt,
                                     first_element,
                                     volume * inverse_reference_volume,
                                     inverse_length2);
      const Sym3T<T> new_cauchy = law.template cauchy<T>(stress, first_element);
      Sym3T<T>       mid_stress;
      for (unsigned int k = 0; k < 6; ++k)
        mid_stress[k] = 0.5 * (old_cauchy[k] + new_cauchy[k]);
      // An element that fails in this step ends it without stress: its
      // stress falls from the old value to zero, and the trapezoid books
      // the half of the step's work the nodes felt (leaving it out is the
      // energy a breaking element would take from the books). One removed
      // before does no work, whatever its shape.
      work += lanes::select<T>(was_intact,
                               dt * volume * det_b * contract(mid_stress, d),
                               T{});

      // Nodal forces -V sigma grad N_a = -sigma cof_a / 6 (row a - 1 of the
      // adjugate); node 0 balances the others.
      Sym3T<T> s6;
      for (unsigned int k = 0; k < 6; ++k)
        s6[k] = new_cauchy[k] * (-1.0 / 6);
      T f0[3] = {T{}, T{}, T{}};
      for (unsigned int a = 0; a < 3; ++a)
      {
        const T *g             = &cof[3 * a];
        const T  fx            = s6[0] * g[0] + s6[3] * g[1] + s6[5] * g[2];
        const T  fy            = s6[3] * g[0] + s6[1] * g[1] + s6[4] * g[2];
        const T  fz            = s6[5] * g[0] + s6[4] * g[1] + s6[2] * g[2];
        force[3 * (a + 1) + 0] = fx;
        force[3 * (a + 1) + 1] = fy;
        force[3 * (a + 1) + 2] = fz;
        f0[0] -= fx;
        f0[1] -= fy;
        f0[2] -= fz;
      }
      for (unsigned int i = 0; i < 3; ++i)
        force[i] = f0[i];
    }

    /// Element @p e's edge matrix (columns x_b - x_0) and velocity
    /// differences, from the positions @p x and velocities @p v.
    HYFRAC_INLINE void
    gather_element(const double *const                      x,
                   const double *const                      v,
                   const std::array<unsigned int, 4> *const connectivity,
                   const unsigned int                       e,
                   Mat3                                    &edges,
                   Mat3                                    &dv)
    {
      const auto   &node = connectivity[e];
      const double *x0   = x + 3 * node[0];
      const double *v0   = v + 3 * node[0];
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
    }
  } // namespace internal

  /**
   * Advances the elements [@p begin, @p end) of @p arrays over @p dt with
   * @p Law, which provides
   *  - increment<T>(D, dt): the material stress increment at the rate of
   *    deformation D,
   *  - update<T>(stress, increment, D, dt, first element, V / V0, 1 / L^2):
   *    the new stored stress from the transported one, returning
   *    (c / L)^2, the element's squared inverse stable step (L the smallest
   *    altitude),
   *  - cauchy<T>(stored stress, first element): the Cauchy stress,
   *  - intact<T>(first element): the mask of elements still in the mesh
   *    (false for failed ones, which carry no stress, do no work, do not
   *    limit the step and are not checked for inversion).
   * Returns the smallest stable step of the block, or -1 with *arrays.failure
   * set if an element is inverted or not finite.
   */
  template <class Law>
  double
  update_element_block(const Law           &law,
                       const ElementArrays &arrays,
                       const unsigned int   begin,
                       const unsigned int   end,
                       const double         dt)
  {
    using internal::Lanes;
    using internal::n_lanes;
    constexpr unsigned int chunk_size = 512; // a multiple of n_lanes
    const unsigned int  n_chunks = (end - begin + chunk_size - 1) / chunk_size;
    std::vector<double> chunk_dt(n_chunks);
    std::vector<unsigned int> chunk_failure(
      n_chunks, dealii::numbers::invalid_unsigned_int);

    const double *const                      x            = arrays.position;
    const double *const                      v            = arrays.velocity;
    const std::array<unsigned int, 4> *const connectivity = arrays.connectivity;
    Sym3 *const                              stresses     = arrays.stress;
    double *const                            volumes      = arrays.volume;
    double *const                            stress_work  = arrays.stress_work;
    double *const                            forces = arrays.element_force;
    const double *const                      inverse_reference_volume
      = arrays.inverse_reference_volume;

    const auto gather = [&](const unsigned int e, Mat3 &edges, Mat3 &dv)
    { internal::gather_element(x, v, connectivity, e, edges, dv); };

    const auto work = [&](const unsigned int c_begin, const unsigned int c_end)
    {
      for (unsigned int c = c_begin; c < c_end; ++c)
      {
        double             max_rate2 = 0;
        const unsigned int e_begin   = begin + c * chunk_size;
        const unsigned int e_end     = std::min(end, e_begin + chunk_size);
        // An element that is inverted or not finite is reported; its rate
        // does not count. A removed element has left the mesh: it carries
        // no stress and may take any shape.
        const auto accept
          = [&](const unsigned int e, const double volume, const double rate2)
        {
          if (!law.template intact<double>(e))
            return;
          const Sym3 &s = stresses[e];
          if (!(volume > 0)
              || !std::isfinite(rate2 + s[0] + s[1] + s[2] + s[3] + s[4]
                                + s[5]))
            chunk_failure[c] = std::min(chunk_failure[c], e);
          else
            max_rate2 = std::max(max_rate2, rate2);
        };

        // Elements that failed before this step carry nothing and keep
        // their last state: a lane group of them, or one of the rest, is
        // skipped (in a shattered scene most of the mesh). Their forces
        // are left as they are: the gather table no longer lists them.
        const auto skip = [&](const unsigned int first, const unsigned int n)
        {
          for (unsigned int l = 0; l < n; ++l)
            if (law.template intact<double>(first + l))
              return false;
          return true;
        };
        unsigned int e = e_begin;
        for (; e + n_lanes <= e_end; e += n_lanes)
        {
          if (skip(e, n_lanes))
            continue;
          // Each element's entries as doubles, then the lanes built from
          // them in registers (lanes::from_lanes).
          Mat3 element_edges[n_lanes], element_dv[n_lanes];
          for (unsigned int l = 0; l < n_lanes; ++l)
            gather(e + l, element_edges[l], element_dv[l]);
          Mat3T<Lanes> edges, dv;
          Sym3T<Lanes> stress;
          for (unsigned int k = 0; k < 9; ++k)
          {
            edges[k] = lanes::from_lanes<Lanes>(
              [&](const unsigned int l) { return element_edges[l][k]; });
            dv[k] = lanes::from_lanes<Lanes>([&](const unsigned int l)
                                             { return element_dv[l][k]; });
          }
          for (unsigned int k = 0; k < 6; ++k)
            stress[k] = lanes::from_lanes<Lanes>(
              [&](const unsigned int l) { return stresses[e + l][k]; });
          Lanes work_done = lanes::from_lanes<Lanes>(
            [&](const unsigned int l) { return stress_work[e + l]; });
          const Lanes inverse_volume = lanes::from_lanes<Lanes>(
            [&](const unsigned int l)
            { return inverse_reference_volume[e + l]; });
          Lanes volume, rate2;
          Lanes force[12];
          internal::element_update<Lanes>(law,
                                          dt,
                                          edges,
                                          dv,
                                          inverse_volume,
                                          e,
                                          stress,
                                          work_done,
                                          force,
                                          volume,
                                          rate2);
          for (unsigned int l = 0; l < n_lanes; ++l)
          {
            for (unsigned int k = 0; k < 6; ++k)
              stresses[e + l][k] = stress[k][l];
            stress_work[e + l] = work_done[l];
            volumes[e + l]     = volume[l];
            double *f          = forces + 12 * (e + l);
            for (unsigned int k = 0; k < 12; ++k)
              f[k] = force[k][l];
            accept(e + l, volume[l], rate2[l]);
          }
        }
        for (; e < e_end; ++e)
        {
          if (skip(e, 1))
            continue;
          Mat3   edges, dv;
          double force[12], volume, rate2;
          gather(e, edges, dv);
          internal::element_update<double>(law,
                                           dt,
                                           edges,
                                           dv,
                                           inverse_reference_volume[e],
                                           e,
                                           stresses[e],
                                           stress_work[e],
                                           force,
                                           volume,
                                           rate2);
          volumes[e] = volume;
          std::copy(force, force + 12, forces + 12 * e);
          accept(e, volume, rate2);
        }
        chunk_dt[c] = max_rate2 > 0 ? 1.0 / std::sqrt(max_rate2)
                                    : std::numeric_limits<double>::max();
      }
    };
    dealii::parallel::apply_to_subranges(0U, n_chunks, work, 1);

    const auto failed
      = std::min_element(chunk_failure.begin(), chunk_failure.end());
    if (failed != chunk_failure.end()
        && *failed != dealii::numbers::invalid_unsigned_int)
    {
      arrays.failure->element = *failed;
      arrays.failure->volume  = volumes[*failed];
      return -1;
    }
    return n_chunks == 0 ? std::numeric_limits<double>::max()
                         : *std::min_element(chunk_dt.begin(), chunk_dt.end());
  }
} // namespace hyfrac

#endif
