// Kinematics and objectivity of the Truesdell-rate element update.
//
// 1. Simple shear to g = 2 with every node prescribed (F = [[1, g], [0, 1]]):
//    the Truesdell rate of linear hypoelasticity integrates in closed form to
//    sigma_12 = G g, sigma_11 = G g^2, all others zero (doc/references.md,
//    "Simple shear"); within 1e-6 relative to G g^2.
// 2. A pre-stressed body carried through a full turn of exact rigid rotation
//    (nodes placed on R(theta) X every step): the stress must come back to
//    itself and its invariants stay put, within 1e-6.
// 3. Patch test: an irregular mesh under a homogeneous deformation rate,
//    boundary nodes prescribed, interior nodes free: every element carries the
//    same stress and the interior nodes follow the linear field (round-off).
// 4. Large volumetric deformations, every node prescribed, where the
//    objective rates part (the tr(D) sigma term, which simple shear and
//    rotations do not see): uniaxial strain F = diag(l, 1, 1) to l = 0.7,
//    where sigma' = l' / l ((lambda + 2 G) + sigma) integrates to
//    sigma_11 = (lambda + 2 G)(l - 1) and sigma_22 = sigma_33 = lambda
//    (1 - 1 / l) (Oldroyd: (lambda + 2 G)(l^2 - 1) / 2 and lambda ln l;
//    Jaumann and Green-Naghdi, W = 0 here: (lambda + 2 G) ln l and lambda
//    ln l); and hydrostatic compression F = l I to l = 0.8, sigma = 3 K
//    (1 - 1 / l) I (Oldroyd 3 K (l^2 - 1) / 2, Jaumann 3 K ln l). The
//    update is second order in the step, whose error here is about
//    (rate dt)^2 = 1e-7 relative: within 1e-5 of the largest stress.

#include "tests.h"

#include <deal.II/base/tensor.h>
#include <hyfrac/material/material_model.h>

using namespace hyfrac;
using namespace hyfrac_test;

namespace
{
  const std::string material = material_section(7850, 200e9, 0.3);

  void
  simple_shear()
  {
    const double      g = 2, end_time = 0.05, rate = g / end_time;
    const std::string prm = R"(
subsection Simulation
  set End time = )" + std::to_string(end_time)
                            + R"(
  set Gravity = 0, 0, 0
end
)" + output_section("shear") + R"(
subsection Bodies
  set Names = block
  subsection block
    set Box subdivisions = 2, 2, 2
    subsection Boundary conditions
      set Prescribed velocity boundaries = all
      set Prescribed velocity = )"
                            + std::to_string(rate) + R"( * y; 0; 0
    end)" + material + R"(
  end
end)";
    Simulator simulator(write_prm("shear", prm));
    simulator.run();
    const double G         = 200e9 / (2 * 1.3);
    double       max_error = 0;
    for (const auto &s : simulator.solid().stress)
    {
      const double expected[6] = {G * g * g, 0, 0, G * g, 0, 0};
      for (unsigned int k = 0; k < 6; ++k)
        max_error = std::max(max_error, std::abs(s[k] - expected[k]));
    }
    std::cout << "simple shear: " << simulator.n_steps()
              << " steps, sigma_11 = " << simulator.solid().stress[0][0]
              << ", sigma_12 = " << simulator.solid().stress[0][3] << std::endl;
    check("simple shear, max stress error / (G g^2)",
          max_error / (G * g * g),
          0,
          1e-6);
  }

  /// Every node of a 2 x 2 x 2 box of steel prescribed v = -rate (X, s Y,
  /// s Z) (X the reference position: x = (1 - rate t) X) until stretch
  /// @p l; the largest deviation of any element's stress from @p expected,
  /// relative to its largest component.
  double
  homogeneous_compression(const std::string &name,
                          const double       l,
                          const bool         hydrostatic,
                          const Sym3        &expected)
  {
    const double      end_time = 0.05, rate = (1 - l) / end_time;
    const std::string v = std::to_string(-rate);
    const std::string velocity
      = v + " * x; " + (hydrostatic ? v + " * y; " + v + " * z" : "0; 0");
    const std::string prm = R"(
subsection Simulation
  set End time = )" + std::to_string(end_time)
                            + R"(
  set Gravity = 0, 0, 0
end
)" + output_section(name) + R"(
subsection Bodies
  set Names = block
  subsection block
    set Box subdivisions = 2, 2, 2
    subsection Boundary conditions
      set Prescribed velocity boundaries = all
      set Prescribed velocity = )"
                            + velocity + R"(
    end)" + material + R"(
  end
end)";
    Simulator simulator(write_prm(name, prm));
    simulator.run();
    double largest = 0, error = 0;
    for (unsigned int k = 0; k < 6; ++k)
      largest = std::max(largest, std::abs(expected[k]));
    for (const auto &s : simulator.solid().stress)
      for (unsigned int k = 0; k < 6; ++k)
        error = std::max(error, std::abs(s[k] - expected[k]));
    std::cout << name << ": " << simulator.n_steps() << " steps, sigma_11 = "
              << simulator.solid().stress[0][0] << " (expected " << expected[0]
              << "), sigma_22 = " << simulator.solid().stress[0][1]
              << " (expected " << expected[1] << ")" << std::endl;
    return error / largest;
  }

  void
  volumetric_rates()
  {
    const double E = 200e9, nu = 0.3, G = E / (2 * (1 + nu)),
                 lambda = E * nu / ((1 + nu) * (1 - 2 * nu)),
                 K      = lambda + 2 * G / 3;
    {
      const double l = 0.7;
      const Sym3   expected{{(lambda + 2 * G) * (l - 1),
                             lambda * (1 - 1 / l),
                             lambda * (1 - 1 / l),
                             0,
                             0,
                             0}};
      check("uniaxial strain to l = 0.7 (Truesdell), max stress error "
            "/ |sigma|",
            homogeneous_compression("uniaxial", l, false, expected),
            0,
            1e-5);
    }
    {
      const double l = 0.8, p = 3 * K * (1 - 1 / l);
      check("hydrostatic compression to l = 0.8 (Truesdell), max stress "
            "error / |sigma|",
            homogeneous_compression("hydrostatic", l, true, {{p, p, p, 0, 0, 0}}),
            0,
            1e-5);
    }
  }

  // Principal invariants of a symmetric stress.
  std::array<double, 3>
  invariants(const Sym3 &s)
  {
    const double i1 = s[0] + s[1] + s[2];
    const double i2 = s[0] * s[1] + s[1] * s[2] + s[2] * s[0] - s[3] * s[3]
                      - s[4] * s[4] - s[5] * s[5];
    const double i3 = s[0] * s[1] * s[2] + 2 * s[3] * s[4] * s[5]
                      - s[0] * s[4] * s[4] - s[1] * s[5] * s[5]
                      - s[2] * s[3] * s[3];
    return {{i1, i2, i3}};
  }

  void
  rigid_rotation()
  {
    const std::string prm = R"(
subsection Simulation
  set Gravity = 0, 0, 0
end
)" + output_section("rotation")
                            + R"(
subsection Bodies
  set Names = block
  subsection block
    set Box subdivisions = 2, 2, 2
    set Initial stress = 1e8, -2e8, 5e7, 3e7, -1e7, 2e7)"
                            + material + R"(
  end
end)";
    Simulator   simulator(write_prm("rotation", prm));
    SolidModel &solid   = simulator.solid();
    const Sym3  initial = solid.stress[0];

    // Rotation about a skew axis through a point off the body.
    const dealii::Tensor<1, 3> axis = []
    {
      dealii::Tensor<1, 3> a;
      a[0] = 1, a[1] = 2, a[2] = 3;
      return a / a.norm();
    }();
    const dealii::Tensor<1, 3> centre = []
    {
      dealii::Tensor<1, 3> c;
      c[0] = 0.3, c[1] = -0.2, c[2] = 0.1;
      return c;
    }();
    const unsigned int n_steps = 500;
    const double       dt      = 1e-6;
    const auto         place   = [&](const double angle)
    {
      const double c = std::cos(angle), s = std::sin(angle);
      for (unsigned int n = 0; n < solid.n_local_nodes(); ++n)
      {
        dealii::Tensor<1, 3> p;
        for (unsigned int d = 0; d < 3; ++d)
          p[d] = solid.reference_position[3 * n + d] - centre[d];
        const dealii::Tensor<1, 3> r
          = c * p + s * cross_product_3d(axis, p) + (1 - c) * (axis * p) * axis;
        for (unsigned int d = 0; d < 3; ++d)
        {
          const double old = solid.position.local_element(3 * n + d);
          solid.position.local_element(3 * n + d) = r[d] + centre[d];
          solid.velocity.local_element(3 * n + d)
            = (r[d] + centre[d] - old) / dt;
        }
      }
    };
    for (unsigned int k = 1; k <= n_steps; ++k)
    {
      place(2 * M_PI * k / n_steps);
      solid.materials[0]->update_elements(solid.element_arrays(),
                                          0,
                                          solid.n_elements(),
                                          dt);
    }
    const auto before          = invariants(initial);
    double     invariant_error = 0, stress_error = 0;
    for (const auto &s : solid.stress)
    {
      const auto after = invariants(s);
      for (unsigned int i = 0; i < 3; ++i)
        invariant_error
          = std::max(invariant_error,
                     std::abs(after[i] - before[i]) / std::abs(before[i]));
      for (unsigned int k = 0; k < 6; ++k)
        stress_error
          = std::max(stress_error, std::abs(s[k] - initial[k]) / 2e8);
    }
    check("full turn, invariants, max relative change",
          invariant_error,
          0,
          1e-6);
    check("full turn, stress back to initial / |sigma|", stress_error, 0, 1e-6);
  }

  void
  patch_test()
  {
    // v = A X, a general (non-symmetric) rate, 1/s.
    const double A[3][3]
      = {{2.0, 1.0, -0.5}, {0.3, -1.5, 0.8}, {-0.7, 0.4, 1.0}};
    const double      end_time = 0.01;
    const std::string prm
      = patch_scene("patch", A, end_time, material_section(1000, 1e9, 0.25));
    Simulator simulator(write_prm("patch", prm));
    simulator.run();
    const SolidModel &solid = simulator.solid();

    unsigned int interior       = 0;
    double       position_error = 0;
    for (unsigned int n = 0; n < solid.n_owned_nodes(); ++n)
      if (solid.node_boundary_ids[n] == 0)
      {
        ++interior;
        for (unsigned int i = 0; i < 3; ++i)
        {
          double expected = solid.reference_position[3 * n + i];
          for (unsigned int j = 0; j < 3; ++j)
            expected
              += end_time * A[i][j] * solid.reference_position[3 * n + j];
          position_error
            = std::max(position_error,
                       std::abs(solid.position.local_element(3 * n + i)
                                - expected));
        }
      }
    Sym3 mean{};
    for (const auto &s : solid.stress)
      for (unsigned int k = 0; k < 6; ++k)
        mean[k] += s[k] / solid.n_elements();
    double scale = 0, deviation = 0;
    for (unsigned int k = 0; k < 6; ++k)
      scale = std::max(scale, std::abs(mean[k]));
    for (const auto &s : solid.stress)
      for (unsigned int k = 0; k < 6; ++k)
        deviation = std::max(deviation, std::abs(s[k] - mean[k]) / scale);
    std::cout << "patch test: " << solid.n_elements() << " tetrahedra, "
              << interior << " interior nodes, " << simulator.n_steps()
              << " steps" << std::endl;
    check_true("patch test has interior nodes", interior > 0);
    check("patch test, interior node off the linear field (m)",
          position_error,
          0,
          1e-10);
    check("patch test, element stress spread / |sigma|", deviation, 0, 1e-9);
  }
} // namespace

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  simple_shear();
  rigid_rotation();
  patch_test();
  volumetric_rates();
}
