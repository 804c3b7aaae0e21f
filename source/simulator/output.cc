// The Simulator's output: the parameters used, the statistics row and the
// frame and snapshot of each frame time, the progress lines, the timing
// summary and the test harness's summary file.

#include <deal.II/base/mpi.h>
#include <filesystem>
#include <hyfrac/base/atomic_file.h>
#include <hyfrac/fracture/fracture.h>
#include <hyfrac/fracture/fragments.h>
#include <hyfrac/output/checkpoints.h>
#include <hyfrac/output/frame_output.h>
#include <hyfrac/output/snapshot_writer.h>
#include <hyfrac/particles/debris.h>
#include <hyfrac/simulator/simulator.h>
#include <iomanip>
#include <sstream>

namespace hyfrac
{
  using namespace dealii;

  void
  Simulator::write_parameter_files(const ParameterHandler &prm) const
  {
    if (Utilities::MPI::this_mpi_process(communicator) == 0)
    {
      std::filesystem::create_directories(output_directory);
      std::ostringstream prm_text, json_text;
      prm.print_parameters(prm_text, ParameterHandler::ShortPRM);
      prm.print_parameters(json_text, ParameterHandler::JSON);
      write_file_atomically(output_directory + "/parameters.prm",
                            prm_text.str());
      write_file_atomically(output_directory + "/parameters.json",
                            json_text.str());
    }
  }

  void
  Simulator::open_output()
  {

    stats = Statistics(output_directory + "/statistics.txt");
  }

  void
  Simulator::open_snapshots(const bool fresh_run)
  {
    if (snapshot_mode == "true"
        || (snapshot_mode == "auto" && fracture_model != nullptr))
      snapshots = std::make_unique<SnapshotWriter>(output_directory,
                                                   communicator,
                                                   fresh_run);
  }

  void
  Simulator::write_frame()
  {
    const Balance b = balance();
    stats.add("time (s)", current_time);
    stats.add("steps", step_number);
    stats.add("time step (s)", previous_step);
    stats.add("kinetic energy (J)", b.kinetic_energy);
    stats.add("strain energy (J)", b.strain_energy);
    stats.add("external work (J)", b.external_work);
    stats.add("contact energy (J)", b.contact_energy);
    stats.add("friction work (J)", b.friction_work);
    stats.add("energy balance error (relative)", b.relative_error);
    stats.add("momentum x (kg m/s)", b.momentum[0]);
    stats.add("momentum y (kg m/s)", b.momentum[1]);
    stats.add("momentum z (kg m/s)", b.momentum[2]);
    stats.add("max penetration (m)", b.max_penetration);
    if (boundary_surface)
      stats.add("surface contact force (N)", b.surface_contact_force);
    if (!solid_model->plastic_state.empty())
      stats.add("plastic work (J)", solid_model->plastic_work());
    if (!solid_model->hydro_state.empty())
    {
      stats.add("internal energy (J)", solid_model->internal_energy());
      stats.add("viscous work (J)", solid_model->viscous_work());
    }
    // Every particle of every rank, gathered once for the census and the
    // frame (the debris exists only where something can fail).
    const ParticleCloud *every_particle
      = debris_cloud ? &debris_cloud->all_particles() : nullptr;
    if (!solid_model->failed.empty())
    {
      stats.add("failed elements", solid_model->n_failed_elements());
      const FragmentCensus census
        = FragmentCensus::take(*solid_model, every_particle);
      stats.add("fragments", census.piece_mass.size());
      stats.add("large fragments (>= 1 % of the mass)",
                census.n_pieces_of_at_least(0.01 * initial_mass));
      stats.add("largest fragment (mass fraction)",
                census.piece_mass.empty()
                  ? 0.0
                  : census.piece_mass[0] / initial_mass);
      if (debris_cloud)
        stats.add("particles inside intact material", census.particles_inside);
    }
    if (debris_cloud)
    {
      const Debris &debris = *debris_cloud;
      stats.add("particles", b.n_particles);
      stats.add("lost particles", b.n_lost_particles);
      stats.add("merged births", debris.n_merged);
      stats.add("mesh mass (kg)", b.mesh_mass);
      stats.add("particle mass (kg)", b.particle_mass);
      stats.add("lost mass (kg)", b.lost_particle_mass);
      stats.add("mass error (relative)",
                (b.mesh_mass + b.particle_mass - initial_mass) / initial_mass);
      double               particle_kinetic = 0;
      const ParticleCloud &c                = debris.cloud();
      for (std::size_t i = 0; i < c.size(); ++i)
        for (unsigned int d = 0; d < 3; ++d)
          particle_kinetic
            += 0.5 * c.mass[i] * c.velocity[3 * i + d] * c.velocity[3 * i + d];
      if (debris.distributed())
        particle_kinetic = Utilities::MPI::sum(particle_kinetic, communicator);
      stats.add("particle kinetic energy (J)", particle_kinetic);
      stats.add("debris potential energy (J)", debris.potential_energy());
      stats.add("debris interaction work (J)", b.debris_interaction_work);
      stats.add("conversion energy loss (J)", b.conversion_loss);
      stats.add("conversion momentum error (kg m/s)",
                conversion_momentum_error);
      double eroded = 0;
      for (unsigned int e = 0; e < solid_model->n_elements(); ++e)
        if (solid_model->failed[e])
          eroded += solid_model->stress_work[e];
      stats.add("eroded energy (J)", Utilities::MPI::sum(eroded, communicator));
    }
    stats.end_row(Utilities::MPI::this_mpi_process(communicator) == 0);
    if (stats.column("time (s)").size() == 1)
      summary_ranges.check_columns(stats, file);

    if (write_frames || snapshots)
    {
      const SolidModel &solid = *solid_model;
      auto              v     = solid.velocity;
      const double      half  = 0.5 * previous_step;
      for (unsigned int i = 0; i < 3 * solid.n_owned_nodes(); ++i)
        v.local_element(i)
          += half * solid.force.local_element(i) * solid.inverse_mass[i];
      v.update_ghost_values();
      if (debris_cloud)
      {
        const ParticleCloud &c = *every_particle;
        std::vector<double>  pv(c.velocity);
        for (std::size_t i = 0; i < c.size(); ++i)
          for (unsigned int d = 0; d < 3; ++d)
            pv[3 * i + d] += half * c.force[3 * i + d] / c.mass[i];
        if (write_frames)
          frames->write(solid, v, current_time, &c, &pv);
        if (snapshots)
          snapshots->write(solid,
                           v,
                           &c,
                           &pv,
                           fracture_model->rule() == Fracture::Rule::node
                             ? "node"
                             : "element",
                           current_time,
                           step_number,
                           n_snapshots);
      }
      else
      {
        if (write_frames)
          frames->write(solid, v, current_time);
        if (snapshots)
          snapshots->write(solid,
                           v,
                           nullptr,
                           nullptr,
                           "none",
                           current_time,
                           step_number,
                           n_snapshots);
      }
      if (snapshots)
        ++n_snapshots;
    }
    while (frame_interval > 0
           && next_frame * frame_interval <= current_time * (1 + 1e-12))
      ++next_frame;
  }

  void
  Simulator::print_progress(const bool last)
  {
    const double wall = wall_timer.wall_time();
    if (!last
        && (progress_interval <= 0 || wall - last_progress < progress_interval))
      return;
    last_progress               = wall;
    const double       fraction = end_time > 0 ? current_time / end_time : 1;
    std::ostringstream line;
    line << std::setprecision(3) << std::scientific << "  t = " << current_time
         << " s" << std::fixed << std::setprecision(1) << " (" << 100 * fraction
         << " %), step " << step_number << ", " << std::setprecision(0)
         << step_number / std::max(wall, 1e-9) << " steps/s, "
         << std::setprecision(1)
         << (fraction > 0 ? wall * (1 - fraction) / fraction : 0.0)
         << " s left";
    pcout << line.str() << std::endl;
  }

  void
  Simulator::print_timing()
  {
    const double       wall = wall_timer.wall_time();
    std::ostringstream summary;
    summary << std::setprecision(3) << "hyfrac: " << step_number << " steps in "
            << wall << " s: "
            << double(solid_model->n_global_elements()) * step_number / wall
            << " element-steps/s;";
    for (const auto &[name, seconds] :
         timer.get_summary_data(TimerOutput::total_wall_time))
      summary << " " << name << " " << std::setprecision(1) << std::fixed
              << 100 * seconds / wall << " %" << std::defaultfloat;
    pcout << summary.str() << std::endl;
    // The parts of the step with their spread over the ranks, in a file:
    // the breakdown of the benchmarks.
    timer.print_wall_time_statistics(communicator);
    if (Utilities::MPI::this_mpi_process(communicator) == 0)
      write_file_atomically(output_directory + "/timing.txt",
                            summary.str() + "\n" + timing_text.str());
  }

  void
  Simulator::write_test_summary() const
  {
    std::ostringstream out;
    out << std::setprecision(5);
    out << "frames = " << frames->n_frames() << '\n';
    if (summary_ranges.empty())
      for (const auto &c : stats.columns())
        out << c << " = " << stats.last(c) << '\n';
    else
      out << summary_ranges.report(stats);
    write_file_atomically("output", out.str());
  }
} // namespace hyfrac
