// Contact between the surfaces of bodies (Section 3.1 and equation 4 of the
// paper), against analytic solutions and conservation laws:
// 1. two identical elastic bars (nu = 0, so c = sqrt(E / rho) exactly) in a
//    head-on collision, one at rest: they swap velocities; the contact
//    stress plateau is rho c v / 2 and the contact lasts 2 L / c (1D wave
//    theory: the compression wave runs to the far end and back), each
//    within 3 %;
// 2. an elastic block sliding down a deformable slab under gravity tilted
//    by a = 30 degrees (the slab horizontal, clamped at its base): its
//    acceleration is g (sin a - mu cos a) within 3 % (Coulomb's law for a
//    rigid block, which the block's centre of mass obeys);
// 3. an elastic ball dropped on a clamped steel plate: the energy balance
//    (kinetic + strain + contact springs against the initial energy, the
//    work of gravity and of friction) holds within 2 % at every step, and
//    no node penetrates deeper than 2 % of the ball's smallest element
//    altitude;
// 4. self contact: a granite bar (made strong) cut in two by a layer of failed
// elements,
//    the halves thrown at each other: they collide, never interpenetrate
//    (1 % of the element size), and separate with their momenta reversed
//    (an elastic collision of equal bodies) within 5 %;
// 5. a cube's vertex glancing over a block's face and off its edge, without
//    friction, dashpots or external forces: the angular momentum stays at
//    round-off (each spring's force and its reaction on one line, also for
//    the vertex pressed beside its triangles beyond the edge);
// 6. a single intact body has no boundary surface and never searches.
// Checks 1 and 3 run with both treatments of two bodies' contact
// (Contact/Passes = two, and one: only the first-named body's nodes are
// slaves, the ball's in 3), to the same tolerances.

#include "tests.h"

#include <hyfrac/contact/boundary_surface.h>
#include <hyfrac/fracture/fracture.h>
#include <hyfrac/material/material_model.h>

using namespace hyfrac;
using namespace hyfrac_test;

namespace
{
  /// Mass and momentum of body @p b (this rank's nodes).
  std::pair<double, dealii::Tensor<1, 3>>
  body_momentum(const SolidModel &solid, const unsigned int b)
  {
    double               mass = 0;
    dealii::Tensor<1, 3> p;
    for (unsigned int n = 0; n < solid.n_owned_nodes(); ++n)
      if (solid.node_body[n] == b)
      {
        const double m = solid.mass.local_element(3 * n);
        mass += m;
        for (unsigned int d = 0; d < 3; ++d)
          p[d] += m * solid.velocity.local_element(3 * n + d);
      }
    return {mass, p};
  }

  std::string
  box(const std::string &name,
      const std::string &lower,
      const std::string &upper,
      const std::string &subdivisions,
      const std::string &extra,
      const std::string &material)
  {
    return "  subsection " + name
           + "\n    set Mesh = box\n    set Box lower corner = " + lower
           + "\n    set Box upper corner = " + upper
           + "\n    set Box subdivisions = " + subdivisions + "\n" + extra
           + material + "  end\n";
  }

  /// "bars" or "bars, one pass": the name of a scene's checks with
  /// Contact/Passes = @p passes.
  std::string
  named(const std::string &scene, const std::string &passes)
  {
    return passes == "two" ? scene : scene + ", one pass";
  }

  void
  bars(const std::string &passes)
  {
    const double      rho = 7800, E = 2e11, v = 10, L = 0.1, A = 1e-4;
    const double      c        = std::sqrt(E / rho);
    const auto        material = material_section(rho, E, 0);
    const std::string name     = named("bars", passes);
    Simulator         simulator(write_prm(
      "bars_" + passes,
      "subsection Simulation\n  set End time = 6e-5\n  set Gravity = 0, 0, "
              "0\nend\n"
        + output_section("bars_" + passes)
        + "subsection Contact\n  set Friction coefficient = 0\n"
                  "  set Passes = "
        + passes
        + "\nend\n"
                  "subsection Bodies\n  set Names = a, b\n"
        + box("a",
              "-0.1, 0, 0",
              "0, 0.01, 0.01",
              "40, 4, 4",
              "    set Velocity = 10, 0, 0\n",
              material)
        + box("b", "0, 0, 0", "0.1, 0.01, 0.01", "40, 4, 4", "", material)
        + "end\n"));
    std::vector<std::pair<double, double>> force; // time, N
    while (simulator.advance())
      force.emplace_back(
        simulator.time(),
        simulator.contact().report(MPI_COMM_WORLD).normal_force);
    // The pulse rises and falls over a few steps (the penalty springs'
    // compliance); its duration is taken at half its plateau, the
    // plateau's mean over the middle half of the pulse.
    double first = -1, last = -1;
    for (const auto &[t, f] : force)
      if (f > 0)
      {
        if (first < 0)
          first = t;
        last = t;
      }
    double sum = 0, n = 0;
    for (const auto &[t, f] : force)
      if (t > first + 0.25 * (last - first)
          && t < first + 0.75 * (last - first))
      {
        sum += f;
        ++n;
      }
    const double plateau = sum / n;
    double       start = -1, end = -1;
    for (const auto &[t, f] : force)
      if (f > 0.5 * plateau)
      {
        if (start < 0)
          start = t;
        end = t;
      }
    std::cout << name << ": first to last contact force: "
              << (last - first) / (2 * L / c) << " (2 L / c)" << std::endl;
    check(name + ": contact duration at half the plateau / (2 L / c)",
          (end - start) / (2 * L / c),
          1,
          0.03);
    check(name + ": contact stress plateau / (rho c v / 2)",
          plateau / A / (rho * c * v / 2),
          1,
          0.03);
    const SolidModel &solid = simulator.solid();
    const auto [ma, pa]     = body_momentum(solid, 0);
    const auto [mb, pb]     = body_momentum(solid, 1);
    check(name + ": the moving bar stops: v_a / v", pa[0] / ma / v, 0, 0.03);
    check(name + ": the bar at rest takes its velocity: v_b / v",
          pb[0] / mb / v,
          1,
          0.03);
    check(name + ": energy balance error (relative)",
          simulator.balance().relative_error,
          0,
          1e-3);
  }

  void
  incline()
  {
    const double       angle = M_PI / 6, g = 9.81, mu = 0.3;
    const auto         material = material_section(2000, 2e9, 0.25);
    std::ostringstream gravity;
    gravity << std::setprecision(17) << g * std::sin(angle) << ", 0, "
            << -g * std::cos(angle);
    Simulator simulator(write_prm(
      "incline",
      "subsection Simulation\n  set End time = 0.02\n  set Gravity = "
        + gravity.str() + "\nend\n" + output_section("incline")
        + "subsection Contact\n  set Friction coefficient = 0.3\n"
          "  set Restitution coefficient = 0.5\nend\n"
          "subsection Bodies\n  set Names = slab, block\n"
        + box("slab",
              "0, 0, -0.02",
              "0.3, 0.1, 0",
              "30, 10, 2",
              "    subsection Boundary conditions\n"
              "      set Fixed velocity components = 4: xyz\n    end\n",
              material)
        + box("block",
              "0.02, 0.025, 0",
              "0.07, 0.075, 0.05",
              "5, 5, 5",
              "",
              material)
        + "end\n"));
    // Least-squares slope of the block's velocity over the last 12 ms (the
    // first ones settle the block onto its springs).
    double st = 0, sv = 0, stt = 0, stv = 0, n = 0;
    while (simulator.advance())
    {
      const double t = simulator.time();
      if (t < 0.008)
        continue;
      const auto [m, p] = body_momentum(simulator.solid(), 1);
      const double vx   = p[0] / m;
      st += t;
      sv += vx;
      stt += t * t;
      stv += t * vx;
      ++n;
    }
    const double slope = (n * stv - st * sv) / (n * stt - st * st);
    check("incline: acceleration / (g (sin a - mu cos a))",
          slope / (g * (std::sin(angle) - mu * std::cos(angle))),
          1,
          0.03);
  }

  void
  ball_on_plate(const std::string &passes)
  {
    // With one pass the ball's nodes are the slaves (named first): a convex
    // body above a plane is above it wherever its vertices are, so the
    // plate's nodes, not tested against the ball's faces, cannot be inside
    // it while the ball's nodes are not inside the plate.
    const std::string  name = named("ball", passes);
    const unsigned int ball = passes == "one" ? 0 : 1;
    Simulator          simulator(write_prm(
      "ball_" + passes,
      "subsection Simulation\n  set End time = 3e-4\nend\n"
        + output_section("ball_" + passes)
        + "subsection Contact\n  set Passes = " + passes + "\nend\n"
        + "subsection Bodies\n  set Names = "
        + (ball == 0 ? "ball, plate" : "plate, ball") + "\n"
        + box("plate",
              "-0.05, -0.05, -0.01",
              "0.05, 0.05, 0",
              "20, 20, 2",
              "    subsection Boundary conditions\n"
                       "      set Fixed velocity components = 0: xyz, 1: xyz, 2: "
                       "xyz, 3: xyz\n    end\n",
              material_section(7800, 2e11, 0.3))
        + "  subsection ball\n    set Mesh = sphere\n    set Radius = 0.02\n"
                   "    set Refinements = 1\n    set Translation = 0, 0, 0.0201\n"
                   "    set Velocity = 0, 0, -5\n"
        + material_section(1100, 5e8, 0.35) + "  end\nend\n"));
    const SolidModel  &solid    = simulator.solid();
    double             altitude = std::numeric_limits<double>::max();
    for (unsigned int e = 0; e < solid.n_elements(); ++e)
      if (solid.element_body[e] == ball)
      {
        const auto &c       = solid.connectivity[e];
        double      largest = 0;
        for (unsigned int k = 0; k < 4; ++k)
        {
          dealii::Tensor<1, 3> u, w;
          for (unsigned int d = 0; d < 3; ++d)
          {
            const double a = solid.reference_position[3 * c[(k + 1) % 4] + d];
            u[d] = solid.reference_position[3 * c[(k + 2) % 4] + d] - a;
            w[d] = solid.reference_position[3 * c[(k + 3) % 4] + d] - a;
          }
          largest = std::max(largest, 0.5 * cross_product_3d(u, w).norm());
        }
        altitude = std::min(altitude, 3 * solid.reference_volume[e] / largest);
      }
    double worst_error = 0, deepest = 0, largest_force = 0;
    while (simulator.advance())
    {
      const auto b  = simulator.balance();
      worst_error   = std::max(worst_error, std::abs(b.relative_error));
      deepest       = std::max(deepest, b.max_penetration);
      largest_force = std::max(largest_force, b.surface_contact_force);
    }
    const auto [m, p] = body_momentum(solid, ball);
    check_true(name + ": it hit the plate and bounced back up",
               largest_force > 0 && p[2] > 0);
    check(name + ": largest energy balance error (relative)",
          worst_error,
          0,
          0.02);
    check(name + ": deepest penetration / smallest altitude of the ball",
          deepest / altitude,
          0,
          0.02);
  }

  void
  self_contact()
  {
    const double h = 0.005;
    Simulator    simulator(write_prm(
      "self",
      "subsection Simulation\n  set End time = 5e-3\n  set Gravity = 0, 0, "
         "0\nend\n"
        + output_section("self")
        + "subsection Contact\n  set Friction coefficient = 0\nend\n"
             "subsection Bodies\n  set Names = bar\n"
             "  subsection bar\n    set Mesh = box\n"
             "    set Box lower corner = -0.0525, 0, 0\n"
             "    set Box upper corner = 0.0525, 0.01, 0.01\n"
             "    set Box subdivisions = 21, 2, 2\n"
             "    set Initial velocity function = x < 0 ? 1 : -1; 0; 0\n"
             "    subsection Material\n      set Library material = granite\n"
             "      set Tensile strength = 100e6\n"
             "    end\n  end\nend\n"));
    SolidModel  &solid = simulator.solid();
    check_true("self contact: the intact bar's surface is closed, no slave "
               "node",
               !simulator.contact().nodes_are_slaves(*simulator.surface()));
    // The middle layer of hexahedra fails: its tetrahedra's vertices all
    // lie on its faces, shared with the halves; no particle is born.
    for (unsigned int e = 0; e < solid.n_elements(); ++e)
    {
      double centre = 0;
      for (const unsigned int n : solid.connectivity[e])
        centre += solid.reference_position[3 * n] / 4;
      if (std::abs(centre) < h / 2)
        solid.material_state.failed[e] = 1;
    }
    simulator.fracture()->collect_failures(solid);
    const auto births = simulator.fracture()->convert(solid, 0);
    check_true("self contact: the cut opens the surface; no particle",
               births.empty()
                 && simulator.contact().nodes_are_slaves(*simulator.surface()));

    const auto left_momentum = [&]()
    {
      double p = 0;
      for (unsigned int n = 0; n < solid.n_owned_nodes(); ++n)
        if (solid.reference_position[3 * n] < 0)
          p += solid.mass.local_element(3 * n)
               * solid.velocity.local_element(3 * n);
      return p;
    };
    const double before  = left_momentum();
    double       deepest = 0, largest_force = 0;
    while (simulator.advance())
    {
      const auto b  = simulator.balance();
      deepest       = std::max(deepest, b.max_penetration);
      largest_force = std::max(largest_force, b.surface_contact_force);
    }
    // The gap between the halves at the end.
    double left = -1, right = 1;
    for (unsigned int n = 0; n < solid.n_owned_nodes(); ++n)
    {
      const double x = solid.position.local_element(3 * n);
      if (solid.reference_position[3 * n] < 0)
        left = std::max(left, x);
      else
        right = std::min(right, x);
    }
    check_true("self contact: the halves collided and are apart again",
               largest_force > 0 && right > left);
    check("self contact: left half's momentum after / before",
          left_momentum() / before,
          -1,
          0.05);
    check("self contact: deepest penetration / element size",
          deepest / h,
          0,
          0.01);
  }

  /// sum m x x v over this rank's nodes, and sum m |x| |v| for its scale.
  std::pair<dealii::Tensor<1, 3>, double>
  angular_momentum(const SolidModel &solid)
  {
    dealii::Tensor<1, 3> l;
    double               scale = 0;
    for (unsigned int n = 0; n < solid.n_owned_nodes(); ++n)
    {
      dealii::Tensor<1, 3> x, v;
      for (unsigned int d = 0; d < 3; ++d)
      {
        x[d] = solid.position.local_element(3 * n + d);
        v[d] = solid.velocity.local_element(3 * n + d);
      }
      const double m = solid.mass.local_element(3 * n);
      l += m * cross_product_3d(x, v);
      scale += m * x.norm() * v.norm();
    }
    return {l, scale};
  }

  /**
   * A cube glances on its vertex over a block's face and off its edge,
   * without friction, dashpots, gravity or supports: every force is a
   * pair on one line (the elements' forces of a symmetric stress, each
   * contact spring and its reaction), so the leapfrog keeps sum m x_{n+1}
   * x v_{n+1/2} = sum m x_n x v_{n-1/2} + dt sum x_n x F_n exactly and the
   * angular momentum stays at round-off. The vertex, pressed into the
   * face, slides beyond its edge and stays in contact beside its
   * triangles (doc/contact.md). A reaction there at the nearest point of
   * the triangle instead of the slave's projection is a couple, the
   * spring's force times the distance beside: it changed the angular
   * momentum by 5.8e-7 of sum m |x| |v|.
   */
  void
  vertex_off_an_edge()
  {
    // The cube's diagonal (1, 1, 1) turned onto +z: about (1, -1, 0) by
    // acos(1 / sqrt 3); its lowest vertex then 0.005 sqrt 3 below its
    // centre, 20 um above the block and 0.5 mm before its edge, moving at
    // 20 m/s towards it.
    const std::string soft = material_section(1100, 5e8, 0.35);
    Simulator         simulator(write_prm(
      "off_an_edge",
      "subsection Simulation\n  set End time = 1e-4\n  set Gravity = 0, 0, "
              "0\nend\n"
        + output_section("off_an_edge")
        + "subsection Contact\n  set Friction coefficient = 0\nend\n"
                  "subsection Bodies\n  set Names = cube, block\n"
        + box("cube",
              "-0.005, -0.005, -0.005",
              "0.005, 0.005, 0.005",
              "1, 1, 1",
              "    set Rotation axis = 1, -1, 0\n"
                      "    set Rotation angle = "
                + std::to_string(std::acos(1 / std::sqrt(3.0)) * 180 / M_PI)
                + "\n    set Translation = 0.0195, 0.005, "
                + std::to_string(0.005 * std::sqrt(3.0) + 2e-5)
                + "\n    set Velocity = 20, 0, -2\n",
              soft)
        + box(
          "block", "-0.02, -0.02, -0.01", "0.02, 0.02, 0", "4, 4, 1", "", soft)
        + "end\n"));
    simulator.advance();
    const auto [start, scale] = angular_momentum(simulator.solid());
    double worst = 0, largest_force = 0;
    while (simulator.advance())
    {
      worst
        = std::max(worst,
                   (angular_momentum(simulator.solid()).first - start).norm()
                     / scale);
      largest_force
        = std::max(largest_force,
                   simulator.contact().report(MPI_COMM_WORLD).normal_force);
    }
    std::cout << "vertex off an edge: largest normal force " << largest_force
              << " N, largest angular momentum change " << worst
              << " of sum m |x| |v|" << std::endl;
    check_true("vertex off an edge: it pressed the face (normal force above "
               "1 N)",
               largest_force > 1);
    check("vertex off an edge: largest |change of sum m x x v| / "
          "sum m |x| |v|",
          worst,
          0,
          1e-11);
  }

  void
  single_body()
  {
    Simulator simulator(
      write_prm("single",
                "subsection Simulation\n  set End time = 1e-4\nend\n"
                  + output_section("single")
                  + "subsection Bodies\n  set Names = cube\n"
                  + box("cube",
                        "0, 0, 0",
                        "0.1, 0.1, 0.1",
                        "2, 2, 2",
                        "",
                        material_section(1000, 1e9, 0.3))
                  + "end\n"));
    simulator.run();
    check_true("a single intact body has no master segments and no search",
               simulator.surface() == nullptr
                 && simulator.contact().n_searches() == 0);
  }
} // namespace

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  // Both treatments of two bodies' contact (Contact/Passes).
  for (const std::string passes : {"two", "one"})
  {
    bars(passes);
    ball_on_plate(passes);
  }
  incline();
  self_contact();
  vertex_off_an_edge();
  single_body();
}
