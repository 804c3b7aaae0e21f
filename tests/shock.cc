// Equation of state, internal energy and bulk viscosity.
//
// 1. Mie-Grueneisen (equation 8) at one point against its closed form in
//    compression and in tension, and the isentropic sound speed against a
//    finite difference of p along dE = -p dJ.
// 2. Symmetric plate impact, OFHC copper at 1000 m/s (doc/references.md:
//    Us = c0 + s up = 4684.5 m/s, P = rho0 Us up = 20.92 GPa with
//    rho0 = 8930 kg/m^3, c0 = 3940 m/s, s = 1.489, up = 500 m/s): a column
//    of tetrahedra, 20 mm long, lateral rollers (uniaxial strain), the two
//    halves approaching at +-500 m/s. By symmetry the mid-plane is a rigid
//    wall.
//    - Shock speed from the kinetic energy: each half loses
//      rho0 A Us up^2 / 2 per second while the shock runs through it (the
//      shocked material is at rest), so Us = -dKE/dt / (rho0 A up^2) from
//      a least-squares fit; within 3 %.
//    - Pressure behind the shock: mean equation-of-state pressure of the
//      elements between 1 mm from the mid-plane and 1 mm behind the front;
//      within 3 % (strength adds 2/3 Y to the axial stress, not to p).
//    - Ringing: the largest deviation of 0.5 mm slab means of the pressure
//      from the plateau, at most 3 % with the default bulk viscosity; the
//      same run without viscosity rings more.
//    - Energy: kinetic + internal (equation 7, which includes the viscous
//      and plastic work) = initial kinetic energy within 0.5 % (there is no
//      external work); the internal energy agrees with the work of the
//      stresses on the nodes within 0.5 %.

#include "tests.h"

#include <hyfrac/material/equation_of_state.h>

using namespace hyfrac;
using namespace hyfrac_test;

namespace
{
  void
  mie_grueneisen_point()
  {
    EquationOfState eos;
    eos.type                = EquationOfState::Type::mie_grueneisen;
    eos.reference_density   = 8930;
    eos.bulk_modulus        = 8930 * 3940.0 * 3940.0;
    eos.hugoniot_slope      = 1.489;
    eos.grueneisen          = 2.02;
    eos.largest_compression = 0.9 / 0.489;
    const double K = eos.bulk_modulus, s = 1.489, g = 2.02, E = 3e8;
    for (const double mu : {0.2, -0.1})
    {
      const double J = 1 / (1 + mu);
      const double hugoniot
        = mu > 0 ? K * mu * (1 + mu) / std::pow(1 - (s - 1) * mu, 2) : K * mu;
      const double expected = (1 - g * mu / 2) * hugoniot + g * E;
      double       slope;
      const double p = eos.cold_pressure(J, slope) + g * E;
      check("Mie-Grueneisen pressure at mu = " + std::to_string(mu),
            p,
            expected,
            1e-14);

      // Along an isentrope dE = -p dJ: p(J + dJ, E - p dJ).
      const double dJ = 1e-7 * J;
      double       unused;
      const double p_plus
        = eos.cold_pressure(J + dJ, unused) + g * (E - p * dJ);
      const double p_minus
        = eos.cold_pressure(J - dJ, unused) + g * (E + p * dJ);
      // rho = rho0 / J: drho = -rho0 dJ / J^2.
      const double c2_fd
        = (p_plus - p_minus) / (2 * dJ) * (-J * J / eos.reference_density);
      check("Mie-Grueneisen isentropic sound speed^2 at mu = "
              + std::to_string(mu),
            eos.sound_speed_squared(J, slope, p),
            c2_fd,
            1e-6);
    }
  }

  struct PlateResult
  {
    double shock_speed;
    double pressure;
    double ringing;
    double energy_error;
    double work_mismatch;
  };

  PlateResult
  plate_impact(const std::string &name, const std::string &viscosity)
  {
    const double      end_time = 1.6e-6, rho0 = 8930, up = 500, side = 2e-4;
    const std::string prm = R"(
subsection Simulation
  set End time = 1.6e-6
  set Gravity = 0, 0, 0
end)" + output_section(name, 1e-7)
                            + R"(
subsection Bodies
  set Names = column
  subsection column
    set Box lower corner = -0.01, 0, 0
    set Box upper corner = 0.01, 0.0002, 0.0002
    set Box subdivisions = 201, 2, 2
    set Initial velocity function = if(x < 0, 500, -500); 0; 0
    subsection Boundary conditions
      set Fixed velocity components = 2: y, 3: y, 4: z, 5: z
    end
    subsection Material
      set Library material = OFHC copper
      set Density = 8930
      set Equation of state = Mie-Grueneisen
      subsection Artificial viscosity
)" + viscosity + R"(
      end
    end
  end
end)";
    Simulator simulator(write_prm(name, prm));
    simulator.run();
    const auto &stats   = simulator.statistics();
    const auto  time    = stats.column("time (s)");
    const auto  kinetic = stats.column("kinetic energy (J)");
    const auto  energy  = stats.column("internal energy (J)");
    const auto  work    = stats.column("strain energy (J)");

    PlateResult r;
    // Least-squares slope of KE(t) over [0.4 us, end], times in us.
    double n = 0, st = 0, sk = 0, stt = 0, stk = 0;
    r.energy_error  = 0;
    r.work_mismatch = 0;
    for (unsigned int i = 0; i < time.size(); ++i)
    {
      r.energy_error
        = std::max(r.energy_error,
                   std::abs(kinetic[i] + energy[i] - kinetic[0]) / kinetic[0]);
      r.work_mismatch
        = std::max(r.work_mismatch, std::abs(energy[i] - work[i]) / kinetic[0]);
      if (time[i] < 4e-7)
        continue;
      const double t = 1e6 * time[i];
      n += 1;
      st += t;
      sk += kinetic[i];
      stt += t * t;
      stk += t * kinetic[i];
    }
    const double slope = 1e6 * (n * stk - st * sk) / (n * stt - st * st);
    r.shock_speed      = -slope / (rho0 * side * side * up * up);

    // Pressure behind the shock, the front being (Us - up) t from the middle.
    const SolidModel   &solid = simulator.solid();
    const double        front = (r.shock_speed - up) * end_time;
    std::vector<double> slab_sum(40, 0.0), slab_count(40, 0.0);
    double              sum = 0, count = 0;
    for (unsigned int e = 0; e < solid.n_elements(); ++e)
    {
      double x = 0;
      for (const unsigned int node : solid.connectivity[e])
        x += 0.25 * solid.position.local_element(3 * node);
      const double distance = std::abs(x);
      if (distance < 1e-3 || distance > front - 1e-3)
        continue;
      const double p = solid.material_state.hydro_state[e].pressure;
      sum += p;
      count += 1;
      const unsigned int slab = static_cast<unsigned int>(distance / 5e-4);
      slab_sum[slab] += p;
      slab_count[slab] += 1;
    }
    r.pressure = sum / count;
    r.ringing  = 0;
    for (unsigned int k = 0; k < slab_sum.size(); ++k)
      if (slab_count[k] > 0)
        r.ringing = std::max(r.ringing,
                             std::abs(slab_sum[k] / slab_count[k] - r.pressure)
                               / r.pressure);
    std::cout << name << ": Us = " << r.shock_speed
              << " m/s, p = " << r.pressure << " Pa, ringing " << r.ringing
              << ", energy error " << r.energy_error
              << ", internal energy - stress work " << r.work_mismatch
              << " of the kinetic energy" << std::endl;
    return r;
  }
} // namespace

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv);
  mie_grueneisen_point();

  const PlateResult damped = plate_impact("plate", "");
  check("plate impact: shock speed (m/s)", damped.shock_speed, 4684.5, 0.03);
  check("plate impact: pressure behind the shock (Pa)",
        damped.pressure,
        20.92e9,
        0.03);
  check("plate impact: ringing of the pressure behind the shock (relative)",
        damped.ringing,
        0,
        0.03);
  check("plate impact: kinetic + internal energy = initial (relative)",
        damped.energy_error,
        0,
        0.005);
  check("plate impact: internal energy = stress work (relative)",
        damped.work_mismatch,
        0,
        0.005);

  const PlateResult undamped
    = plate_impact("plate_undamped",
                   "        set Quadratic coefficient = 0\n        set Linear "
                   "coefficient = 0");
  check_true("plate impact: without bulk viscosity the pressure rings more",
             undamped.ringing > damped.ringing);
}
