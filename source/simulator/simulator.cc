#include <deal.II/base/function_parser.h>
#include <deal.II/base/multithread_info.h>
#include <deal.II/base/parallel.h>
#include <deal.II/base/utilities.h>
#include <deal.II/lac/vector.h>
#include <filesystem>
#include <fstream>
#include <hyfrac/base/all_gather.h>
#include <hyfrac/base/atomic_file.h>
#include <hyfrac/base/checkpoint_archive.h>
#include <hyfrac/base/input_error.h>
#include <hyfrac/base/stop_request.h>
#include <hyfrac/contact/boundary_surface.h>
#include <hyfrac/fracture/fracture.h>
#include <hyfrac/fracture/fragments.h>
#include <hyfrac/material/material_model.h>
#include <hyfrac/mesh/body_mesh.h>
#include <hyfrac/output/checkpoints.h>
#include <hyfrac/output/frame_output.h>
#include <hyfrac/output/snapshot_writer.h>
#include <hyfrac/particles/debris.h>
#include <hyfrac/simulator/simulator.h>
#include <hyfrac/surface/surface_parameters.h>
#include <iomanip>
#include <set>
#include <sstream>

namespace hyfrac
{
  using namespace dealii;

  namespace
  {
    std::vector<std::string>
    body_names(ParameterHandler &prm)
    {
      prm.enter_subsection("Bodies");
      const auto names = Utilities::split_string_list(prm.get("Names"));
      prm.leave_subsection();
      return names;
    }

    void
    check_names(const std::vector<std::string> &names,
                const ParameterFile            &file,
                const std::vector<std::string> &path,
                const std::string              &entry,
                const bool                      at_least_one)
    {
      if (at_least_one && names.empty())
        file.error(path, entry, "the scene needs at least one body");
      std::set<std::string> seen;
      for (const auto &n : names)
        if (!seen.insert(n).second)
          file.error(path, entry, "the name '" + n + "' appears twice");
    }
  } // namespace

  void
  Simulator::declare_parameters(ParameterHandler               &prm,
                                const std::vector<std::string> &bodies,
                                const std::vector<std::string> &planes)
  {
    prm.enter_subsection("Simulation");
    {
      prm.declare_entry("End time",
                        "1e-3",
                        Patterns::Double(0),
                        "Simulated time at which the run ends (s).");
      prm.declare_entry(
        "CFL factor",
        "0.9",
        Patterns::Double(0, 1),
        "Time step as a fraction of the stable step, the smallest over all "
        "elements of (smallest altitude) / c, with c = max(c_d, 2 sqrt(K / "
        "rho)), the exact critical step of a regular tetrahedron with lumped "
        "mass (dimensionless, at most 1). Recomputed every step.");
      prm.declare_entry("Gravity",
                        "0, 0, -9.81",
                        vector_pattern(),
                        "Acceleration of gravity (m/s^2).");
      prm.declare_entry(
        "Smallest time step fraction",
        "1e-3",
        Patterns::Double(0, 1),
        "The run stops, naming the element with the smallest altitude, when "
        "the time step falls below this fraction of the first step "
        "(doc/stability.md): an element crushed flat would otherwise stall "
        "the run at ever smaller steps. 0: no limit.");
      prm.declare_entry(
        "Energy growth limit",
        "10",
        Patterns::Double(1),
        "The run stops, naming the fastest node, when the kinetic energy "
        "exceeds this many times the most that the initial energy, gravity "
        "and the prescribed velocities can have supplied by then "
        "(doc/stability.md): a numerical instability, caught within one "
        "step, before it writes garbage.");
      prm.declare_entry("Maximum number of steps",
                        "0",
                        Patterns::Integer(0),
                        "Stop after this many steps even before the end "
                        "time; 0 for no limit.");
      prm.declare_entry(
        "Number of threads",
        "0",
        Patterns::Integer(0),
        "Threads per MPI rank; 0 lets deal.II choose (all cores, or the "
        "environment variable DEAL_II_NUM_THREADS). Results do not depend on "
        "it.");
    }
    prm.leave_subsection();

    prm.enter_subsection("Output");
    {
      prm.declare_entry(
        "Directory",
        "output",
        Patterns::Anything(),
        "Directory for frames, statistics and the parameters used (created "
        "if missing; relative to the current directory).");
      prm.declare_entry(
        "Frame interval",
        "1e-4",
        Patterns::Double(0),
        "Simulated time between frames (s). A frame is written at the first "
        "step at or past its time (the statistics give the exact time). 0: "
        "only the first and the last frame.");
      prm.declare_entry("Write frames",
                        "true",
                        Patterns::Bool(),
                        "Write VTU frames and the PVD series; if false, only "
                        "the statistics are written.");
      prm.declare_entry(
        "Write snapshots",
        "auto",
        Patterns::Selection("auto|true|false"),
        "Write an HDF5 snapshot per frame (snapshots/snapshot-N.h5: the "
        "reference mesh, node positions, vertex damage, failure flags and "
        "the particles with their birth records), which hyfrac-surface "
        "turns into fragment surfaces. auto: in scenes in which something "
        "can break.");
      prm.declare_entry("Progress interval",
                        "5",
                        Patterns::Double(0),
                        "Wall-clock time between progress lines on the "
                        "terminal (s); 0 for none.");
      prm.declare_entry(
        "Test summary",
        "false",
        Patterns::Bool(),
        "At the end, write the last statistics row rounded to 5 digits into "
        "a file 'output' in the current directory (for ctest and numdiff).");
      prm.declare_entry(
        "Summary ranges",
        "",
        Patterns::Anything(),
        "With Test summary: instead of the whole row, one line per column "
        "named here saying whether its last value lies in the range given, "
        "'name: low..high; name: low..high' (for scenes whose exact numbers "
        "rounding decides, as a fracture run's: counts of fragments and "
        "particles, bounds on errors).");
    }
    prm.leave_subsection();

    prm.enter_subsection("Bodies");
    {
      prm.declare_entry(
        "Names",
        "body",
        Patterns::Anything(),
        "Names of the bodies, comma-separated; each is described in a "
        "subsection of that name.");
      for (const auto &name : bodies)
      {
        prm.enter_subsection(name);
        BodyParameters::declare_parameters(prm);
        prm.leave_subsection();
      }
    }
    prm.leave_subsection();

    prm.enter_subsection("Checkpoints");
    {
      prm.declare_entry(
        "Interval",
        "0",
        Patterns::Double(0),
        "Simulated time between checkpoints (s); 0: none at intervals. A "
        "checkpoint (checkpoints/step-N/, the two latest kept) holds the "
        "whole state; SIGTERM or SIGINT always writes one at the end of the "
        "current step and stops the run.");
      prm.declare_entry("Wall interval",
                        "0",
                        Patterns::Double(0),
                        "Wall-clock time between checkpoints (s); 0: none.");
      prm.declare_entry(
        "Resume computation",
        "false",
        Patterns::Selection("false|true|auto"),
        "true: continue from the latest valid checkpoint in the output "
        "directory (an error if there is none); auto: the same, or from the "
        "start if there is none; false: from the start. A resumed run "
        "appends to the frames and statistics of the run it continues, and "
        "needs the same number of MPI ranks.");
    }
    prm.leave_subsection();

    Ground::declare_parameters(prm, planes);
    Fracture::declare_parameters(prm);
    Debris::declare_parameters(prm);
    SurfaceContact::declare_parameters(prm);
    SurfaceParameters::declare_parameters(prm);
  }

  void
  Simulator::read_parameters(const ParameterFile &file, ParameterHandler &prm)
  {
    // First pass: only the names of the bodies and planes, which decide
    // what the second, strict pass declares.
    ParameterHandler names_prm;
    declare_parameters(names_prm, {}, {});
    file.parse(names_prm, /*skip_undefined=*/true);
    const auto bodies = body_names(names_prm);
    const auto planes = Ground::plane_names(names_prm);
    check_names(bodies, file, {"Bodies"}, "Names", true);
    check_names(planes, file, {"Ground"}, "Planes", false);

    declare_parameters(prm, bodies, planes);
    file.parse(prm, /*skip_undefined=*/false);
  }

  void
  Simulator::print_parameters(std::ostream &out)
  {
    ParameterHandler prm;
    declare_parameters(prm, {"body"}, {"plane"});
    prm.print_parameters(out, ParameterHandler::Text);
  }

  Simulator::Simulator(const std::string &parameter_file,
                       const MPI_Comm     communicator)
      : communicator(communicator)
      , file(parameter_file)
      , pcout(std::cout, Utilities::MPI::this_mpi_process(communicator) == 0)
      , timing_out(timing_text,
                   Utilities::MPI::this_mpi_process(communicator) == 0)
      , timer(timing_out, TimerOutput::never, TimerOutput::wall_times)
  {
    ParameterHandler prm;
    read_parameters(file, prm);
    const auto bodies = body_names(prm);
    const auto planes = Ground::plane_names(prm);

    prm.enter_subsection("Simulation");
    end_time   = prm.get_double("End time");
    cfl_factor = prm.get_double("CFL factor");
    if (!(cfl_factor > 0))
      file.error({"Simulation"}, "CFL factor", "must be positive");
    gravity                = ParameterFile::get_vector(prm, "Gravity");
    max_steps              = prm.get_integer("Maximum number of steps");
    smallest_step_fraction = prm.get_double("Smallest time step fraction");
    energy_growth_limit    = prm.get_double("Energy growth limit");
    if (const unsigned int threads = prm.get_integer("Number of threads");
        threads > 0)
      MultithreadInfo::set_thread_limit(threads);
    prm.leave_subsection();

    prm.enter_subsection("Output");
    output_directory  = prm.get("Directory");
    frame_interval    = prm.get_double("Frame interval");
    write_frames      = prm.get_bool("Write frames");
    snapshot_mode     = prm.get("Write snapshots");
    progress_interval = prm.get_double("Progress interval");
    test_summary      = prm.get_bool("Test summary");
    summary_ranges.parse(prm.get("Summary ranges"), file);
    prm.leave_subsection();

    prm.enter_subsection("Checkpoints");
    checkpoint_interval      = prm.get_double("Interval");
    checkpoint_wall_interval = prm.get_double("Wall interval");
    resume_mode              = prm.get("Resume computation");
    prm.leave_subsection();

    prm.enter_subsection("Bodies");
    for (const auto &name : bodies)
    {
      prm.enter_subsection(name);
      body_parameters.emplace_back();
      body_parameters.back().parse_parameters(prm, file, {"Bodies", name});
      prm.leave_subsection();
    }
    prm.leave_subsection();
    ground.parse_parameters(prm, file);
    surface_contact.parse_parameters(prm, file);

    const unsigned int rank = Utilities::MPI::this_mpi_process(communicator);
    if (rank == 0)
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

    std::vector<BodyMesh> meshes;
    for (const auto &body : body_parameters)
      meshes.push_back(make_body_mesh(
        body,
        output_directory + "/meshes"
          + (rank == 0 ? std::string() : "." + std::to_string(rank))));

    solid_model = std::make_unique<SolidModel>(communicator);
    std::vector<std::shared_ptr<MaterialModel>> materials;
    for (const auto &body : body_parameters)
      materials.push_back(body.material);
    const bool bodies_can_touch
      = surface_contact.bodies_can_touch(body_parameters.size());
    solid_model->build(meshes, materials, bodies_can_touch);
    set_initial_conditions(meshes);
    constraints.initialize(*solid_model, body_parameters);
    // Fracture and debris parameters are checked in every scene, but the
    // modules exist only in scenes in which something can break.
    fracture_model = std::make_unique<Fracture>();
    fracture_model->parse_parameters(prm, file);
    debris_cloud = std::make_unique<Debris>();
    debris_cloud->parse_parameters(prm, file);
    if (!solid_model->failed.empty() || bodies_can_touch)
    {
      boundary_surface = std::make_unique<BoundarySurface>();
      boundary_surface->build(*solid_model);
      surface_contact.initialize(*solid_model, body_parameters.size());
    }
    if (!solid_model->failed.empty())
    {
      fracture_model->initialize(*solid_model, *boundary_surface);
      debris_cloud->initialize(*solid_model);
      // Under MPI each rank moves the particles of its slab of space.
      if (Utilities::MPI::n_mpi_processes(communicator) > 1)
        debris_cloud->distribute(communicator);
    }
    else
    {
      fracture_model.reset();
      debris_cloud.reset();
    }
    initial_mass = solid_model->mesh_mass();

    stats       = Statistics(output_directory + "/statistics.txt");
    frames      = std::make_unique<FrameOutput>(output_directory, communicator);
    checkpoints = std::make_unique<Checkpoints>(output_directory, communicator);
    std::string resume_from;
    if (resume_mode != "false")
    {
      std::string skipped;
      resume_from = checkpoints->latest_valid(skipped);
      if (!skipped.empty())
        pcout << "hyfrac: skipped checkpoints: " << skipped << std::endl;
      if (resume_from.empty() && resume_mode == "true")
        file.error({"Checkpoints"},
                   "Resume computation",
                   "no valid checkpoint in " + output_directory
                     + "/checkpoints to resume from");
    }
    if (snapshot_mode == "true"
        || (snapshot_mode == "auto" && fracture_model != nullptr))
      snapshots = std::make_unique<SnapshotWriter>(output_directory,
                                                   communicator,
                                                   resume_from.empty());

    initial_strain_energy = solid_model->stored_elastic_energy();
    const Balance start   = balance();
    initial_energy        = start.kinetic_energy + start.strain_energy;
    total_mass            = initial_mass;
    {
      double fastest = 0;
      for (unsigned int i = 0; i < solid_model->n_owned_nodes(); ++i)
      {
        double v2 = 0;
        for (unsigned int d = 0; d < 3; ++d)
          v2 += std::pow(solid_model->velocity.local_element(3 * i + d), 2);
        fastest = std::max(fastest, v2);
      }
      fastest_initial_speed
        = std::sqrt(Utilities::MPI::max(fastest, communicator));
    }
    if (!resume_from.empty())
    {
      checkpoints->read(resume_from,
                        [this](CheckpointReader &in) { load_state(in); });
      pcout << "hyfrac: resumed from " << resume_from
            << " at t = " << current_time << " s, step " << step_number
            << std::endl;
    }
    install_stop_handlers();

    pcout << "hyfrac: " << parameter_file << ": " << body_parameters.size()
          << " bod" << (body_parameters.size() == 1 ? "y" : "ies") << ", "
          << solid_model->n_global_elements() << " tetrahedra, "
          << solid_model->n_global_nodes() << " nodes, "
          << Utilities::MPI::n_mpi_processes(communicator) << " MPI rank(s) x "
          << MultithreadInfo::n_threads() << " thread(s); output in "
          << output_directory << "/" << std::endl;
  }

  Simulator::~Simulator() = default;

  template <typename Archive, typename Self>
  void
  Simulator::transfer(Archive &a, Self &self)
  {
    a("simulator/time", self.current_time);
    a("simulator/step", self.step_number);
    a("simulator/previous_step", self.previous_step);
    a("simulator/next_step", self.next_step);
    a("simulator/last_stable", self.last_stable);
    a("simulator/initial_strain_energy", self.initial_strain_energy);
    a("simulator/initial_energy", self.initial_energy);
    a("simulator/initial_mass", self.initial_mass);
    a("simulator/next_frame", self.next_frame);
    a("simulator/next_checkpoint", self.next_checkpoint);
    a("simulator/n_snapshots", self.n_snapshots);
    a("simulator/conversion_momentum_error", self.conversion_momentum_error);
    a("simulator/conversion_contact_loss", self.conversion_contact_loss);
    a("simulator/first_step", self.first_step);
  }

  void
  Simulator::save_state(CheckpointWriter &out) const
  {
    transfer(out, *this);
    solid_model->save(out);
    ground.save(out);
    constraints.save(out);
    if (boundary_surface)
    {
      boundary_surface->save(out);
      surface_contact.save(out);
    }
    if (fracture_model)
      fracture_model->save(out);
    if (debris_cloud)
      debris_cloud->save(out);
    frames->save(out);
    stats.save(out);
  }

  void
  Simulator::load_state(CheckpointReader &in)
  {
    transfer(in, *this);
    solid_model->load(in);
    ground.load(in);
    constraints.load(in);
    if (boundary_surface)
    {
      boundary_surface->load(in);
      surface_contact.load(in);
    }
    if (fracture_model)
      fracture_model->load(in);
    if (debris_cloud)
      debris_cloud->load(in);
    frames->load(in);
    stats.load(in);
  }

  bool
  Simulator::checkpoint_if_due()
  {
    const double wall = wall_timer.wall_time();
    int          due  = 0;
    if (checkpoint_interval > 0
        && current_time >= next_checkpoint * checkpoint_interval * (1 - 1e-12))
      due = 1;
    if (checkpoint_wall_interval > 0
        && wall - last_checkpoint_wall >= checkpoint_wall_interval)
      due = 1;
    int stop = stop_signal();
    if (Utilities::MPI::n_mpi_processes(communicator) > 1)
    {
      // Wall clocks and signals differ between ranks: all or none, in one
      // reduction (a stop writes a checkpoint whether one is due or not).
      const int both = Utilities::MPI::max(2 * stop + due, communicator);
      stop           = both / 2;
      due            = both % 2;
    }
    if (due == 0 && stop == 0)
      return true;
    while (checkpoint_interval > 0
           && next_checkpoint * checkpoint_interval
                <= current_time * (1 + 1e-12))
      ++next_checkpoint;
    last_checkpoint_wall = wall;
    const std::string where
      = checkpoints->write(step_number,
                           [this](CheckpointWriter &out) { save_state(out); });
    if (stop == 0)
      return true;
    stopped_by = stop;
    pcout << "hyfrac: stopped by signal " << stop << " at t = " << current_time
          << " s, step " << step_number << "; checkpoint " << where
          << " (continue with Checkpoints/Resume computation = auto)"
          << std::endl;
    return false;
  }

  void
  Simulator::set_initial_conditions(const std::vector<BodyMesh> &meshes)
  {
    SolidModel           &solid = *solid_model;
    std::vector<Point<3>> centre(meshes.size());
    for (unsigned int b = 0; b < meshes.size(); ++b)
    {
      double volume = 0;
      for (const auto &c : meshes[b].cells)
      {
        const auto  &x = meshes[b].vertices;
        const double v = signed_volume(x[c[0]], x[c[1]], x[c[2]], x[c[3]]);
        for (const unsigned int i : c)
          centre[b] += 0.25 * v * x[i];
        volume += v;
      }
      centre[b] /= volume;
    }

    std::vector<std::unique_ptr<FunctionParser<3>>> functions;
    for (const auto &body : body_parameters)
    {
      functions.emplace_back();
      if (!body.initial_velocity_function.empty())
      {
        functions.back() = std::make_unique<FunctionParser<3>>(3);
        functions.back()->initialize("x,y,z",
                                     body.initial_velocity_function,
                                     {{"pi", M_PI}});
      }
    }

    Vector<double> value(3);
    for (unsigned int n = 0; n < solid.n_local_nodes(); ++n)
    {
      const unsigned int    b    = solid.node_body[n];
      const BodyParameters &body = body_parameters[b];
      const double         *r    = &solid.reference_position[3 * n];
      const Point<3>        x(r[0], r[1], r[2]);
      Tensor<1, 3>          v;
      if (functions[b])
      {
        functions[b]->vector_value(x, value);
        for (unsigned int d = 0; d < 3; ++d)
          v[d] = value[d];
      }
      else
        v = body.velocity
            + cross_product_3d(body.angular_velocity, x - centre[b]);
      for (unsigned int d = 0; d < 3; ++d)
        solid.velocity.local_element(3 * n + d) = v[d];
    }
    for (unsigned int e = 0; e < solid.n_elements(); ++e)
      solid.stress[e] = body_parameters[solid.element_body[e]].initial_stress;
  }

  double
  Simulator::compute_internal_forces()
  {
    SolidModel &solid  = *solid_model;
    double      stable = std::numeric_limits<double>::max();
    if (!solid.nodal_volume_ratio.empty())
      solid.update_nodal_volume_ratios();
    for (const auto &block : solid.blocks)
    {
      const double dt = solid.materials[block.body]->update_elements(
        solid, block.begin, block.end, previous_step);
      if (dt < 0)
      {
        stable = dt;
        break;
      }
      stable = std::min(stable, dt);
    }
    stable = Utilities::MPI::min(stable, communicator);
    if (stable < 0)
      report_element_failure();
    solid.gather_element_forces();
    return stable;
  }

  void
  Simulator::report_element_failure() const
  {
    const SolidModel  &solid = *solid_model;
    std::ostringstream message;
    const unsigned int e = solid.failure.element;
    if (e != numbers::invalid_unsigned_int)
    {
      message << "at t = " << current_time << " s, step " << step_number
              << ": body '" << body_parameters[solid.element_body[e]].name
              << "', element " << solid.element_index_in_body[e] << ": ";
      if (std::isfinite(solid.failure.volume) && solid.failure.volume <= 0)
        message << "inverted (volume " << solid.failure.volume << " m^3)";
      else
        message << "field 'stress' or 'volume' is not finite";
    }
    throw RunError(message.str());
  }

  void
  Simulator::add_body_forces()
  {
    // The particles' total force starts from their interaction forces,
    // with gravity and the ground.
    if (debris_cloud)
      debris_cloud->add_external_forces(gravity, ground, average_step());
    if (gravity.norm() == 0)
      return;
    SolidModel &solid = *solid_model;
    for (unsigned int i = 0; i < 3 * solid.n_owned_nodes(); ++i)
      solid.force.local_element(i)
        += solid.mass.local_element(i) * gravity[i % 3];
  }

  void
  Simulator::add_surface_contact_forces()
  {
    if (boundary_surface)
      surface_contact.add_forces(*solid_model,
                                 *boundary_surface,
                                 debris_cloud ? &debris_cloud->cloud()
                                              : nullptr,
                                 debris_cloud && debris_cloud->distributed(),
                                 previous_step,
                                 average_step());
  }

  void
  Simulator::add_ground_forces()
  {
    // Last for the nodes: the ground's friction is computed from the total
    // force.
    ground.add_forces(*solid_model, average_step());
  }

  void
  Simulator::integrate_nodes()
  {
    SolidModel  &solid      = *solid_model;
    const double dt_average = average_step();
    constraints.store_old_velocities(solid);
    double *const       v      = solid.velocity.begin();
    const double *const f      = solid.force.begin();
    const double *const m      = solid.inverse_mass.data();
    const unsigned int  n      = 3 * solid.n_owned_nodes();
    const auto          update = [&](const auto &operation)
    {
      parallel::apply_to_subranges(
        0U,
        n,
        [&](const unsigned int begin, const unsigned int end)
        {
          for (unsigned int i = begin; i < end; ++i)
            operation(i);
        },
        4096);
    };
    update([&](const unsigned int i) { v[i] += dt_average * f[i] * m[i]; });
    constraints.apply(solid, current_time + 0.5 * next_step);
    solid.move_nodes(next_step);
    solid.update_ghosts();
  }

  void
  Simulator::charge_contact_work()
  {
    if (boundary_surface)
      surface_contact.charge_work(*solid_model,
                                  debris_cloud ? &debris_cloud->cloud()
                                               : nullptr,
                                  average_step());
  }

  void
  Simulator::finish_step()
  {
    if (debris_cloud)
      debris_cloud->integrate(average_step(), next_step);

    current_time += next_step;
    previous_step = next_step;
    ++step_number;
    check_energy_growth();
  }

  void
  Simulator::fail_and_convert()
  {
    if (!fracture_model)
      return;
    SolidModel &solid = *solid_model;
    // The total momentum before and after, to check that the conversion
    // moves it from the mesh to the particles intact.
    const auto momentum = [&]()
    {
      Tensor<1, 3> p;
      for (unsigned int i = 0; i < 3 * solid.n_owned_nodes(); ++i)
        p[i % 3]
          += solid.mass.local_element(i) * solid.velocity.local_element(i);
      for (unsigned int d = 0; d < 3; ++d)
        p[d] = Utilities::MPI::sum(p[d], communicator);
      return p + debris_cloud->momentum();
    };
    if (!fracture_model->collect_failures(solid))
      return;
    const Tensor<1, 3> before = momentum();
    // Nodes that leave the mesh, or lose mass (element rule), take the
    // energy of their ground springs with them: booked as conversion loss
    // (a particle born inside the ground starts on it, without a spring).
    const double springs_before = ground.report(solid).spring_energy;
    debris_cloud->add(fracture_model->convert(solid, current_time),
                      ground,
                      gravity);
    conversion_contact_loss
      += springs_before - ground.report(solid).spring_energy;
    conversion_momentum_error
      = std::max(conversion_momentum_error, (momentum() - before).norm());
  }

  double
  Simulator::next_time_step(const double stable_step) const
  {
    double dt = cfl_factor * std::min(stable_step, ground.stable_time_step());
    if (!(dt > 1e-300))
      throw RunError("at t = " + std::to_string(current_time) + " s, step "
                     + std::to_string(step_number)
                     + ": the stable time step collapsed to "
                     + std::to_string(dt) + " s");
    // Only the end time is landed on. Shortening steps to hit every frame
    // time modulates the step periodically, and that parametric forcing
    // made an elastic drop test at a CFL factor of 0.9 blow up; frames are
    // written at the first step at or past their time instead.
    if (step_number > 0 && dt < smallest_step_fraction * first_step)
      report_step_collapse(dt);
    const double left = end_time - current_time;
    if (left > 0 && left < dt)
      dt = left;
    return dt;
  }

  void
  Simulator::report_step_collapse(const double dt) const
  {
    // The element with the smallest altitude now (the step is set by it,
    // or by its neighbours): found only here, never in a normal step.
    const SolidModel &solid = *solid_model;
    const double     *x     = solid.position.begin();
    struct Smallest
    {
      double       altitude;
      unsigned int body, element;
    } mine{std::numeric_limits<double>::max(), 0, 0};
    for (unsigned int e = 0; e < solid.n_elements(); ++e)
    {
      if (!solid.failed.empty() && solid.failed[e])
        continue;
      const auto  &c = solid.connectivity[e];
      Tensor<1, 3> p[4];
      for (unsigned int k = 0; k < 4; ++k)
        for (unsigned int d = 0; d < 3; ++d)
          p[k][d] = x[3 * c[k] + d];
      const double volume
        = std::abs((p[1] - p[0]) * cross_product_3d(p[2] - p[0], p[3] - p[0]))
          / 6;
      for (unsigned int k = 0; k < 4; ++k)
      {
        const Tensor<1, 3> &a = p[(k + 1) % 4], &b = p[(k + 2) % 4],
                           &q = p[(k + 3) % 4];
        const double area     = 0.5 * cross_product_3d(b - a, q - a).norm();
        if (area > 0 && 3 * volume / area < mine.altitude)
          mine = {3 * volume / area,
                  solid.element_body[e],
                  solid.element_index_in_body[e]};
      }
    }
    Smallest smallest = mine;
    for (const Smallest &s :
         all_gather_records(communicator, std::vector<Smallest>{mine}))
      if (s.altitude < smallest.altitude)
        smallest = s;
    std::ostringstream message;
    message << "at t = " << current_time << " s, step " << step_number
            << ": the time step fell to " << dt << " s, below "
            << smallest_step_fraction << " of the first step (" << first_step
            << " s; Simulation/Smallest time step fraction): body '"
            << body_parameters[smallest.body].name << "', element "
            << smallest.element << ", field 'volume': smallest altitude "
            << smallest.altitude << " m";
    throw RunError(message.str());
  }

  void
  Simulator::check_energy_growth() const
  {
    const SolidModel &solid   = *solid_model;
    double            kinetic = 0, fastest = 0;
    unsigned int      fastest_node = 0;
    for (unsigned int n = 0; n < solid.n_owned_nodes(); ++n)
    {
      double v2 = 0;
      for (unsigned int d = 0; d < 3; ++d)
        v2 += std::pow(solid.velocity.local_element(3 * n + d), 2);
      kinetic += 0.5 * solid.mass.local_element(3 * n) * v2;
      if (v2 > fastest)
      {
        fastest      = v2;
        fastest_node = n;
      }
    }
    // The debris' pressure potential is a source of its own (particles born
    // compressed push apart): its work counts as supplied.
    double       debris_work = 0, fastest_particle = 0;
    unsigned int fastest_particle_body = 0;
    if (debris_cloud)
    {
      const ParticleCloud &c         = debris_cloud->cloud();
      double               particles = 0;
      for (std::size_t i = 0; i < c.size(); ++i)
      {
        const double v2 = std::pow(c.velocity[3 * i], 2)
                          + std::pow(c.velocity[3 * i + 1], 2)
                          + std::pow(c.velocity[3 * i + 2], 2);
        particles += 0.5 * c.mass[i] * v2;
        debris_work += c.interaction_work[i];
        if (v2 > fastest_particle)
        {
          fastest_particle      = v2;
          fastest_particle_body = c.body[i];
        }
      }
      // Under MPI each rank holds its own particles (Debris::distribute).
      kinetic += particles;
    }
    {
      const std::vector<double> mine = {kinetic, debris_work};
      std::vector<double>       sums(2);
      Utilities::MPI::sum(mine, communicator, sums);
      kinetic     = sums[0];
      debris_work = sums[1];
    }
    // Gravity can have done at most M |g| (v0 t + |g| t^2 / 2) by now.
    const double g = gravity.norm(), t = current_time;
    const double budget
      = std::abs(initial_energy)
        + total_mass * g * (fastest_initial_speed * t + 0.5 * g * t * t)
        + std::abs(constraints.work(solid)) + std::abs(debris_work);
    if (std::isfinite(kinetic) && kinetic <= energy_growth_limit * budget)
      return;
    // The same decision on every rank: the fastest particle and node of
    // any rank.
    struct FastestParticle
    {
      double       speed2;
      unsigned int body;
    } particle{fastest_particle, fastest_particle_body};
    for (const FastestParticle &f :
         all_gather_records(communicator,
                            std::vector<FastestParticle>{particle}))
      if (f.speed2 > particle.speed2)
        particle = f;
    fastest_particle      = particle.speed2;
    fastest_particle_body = particle.body;
    if (fastest_particle > 0
        && !(fastest_particle <= Utilities::MPI::max(fastest, communicator)))
    {
      std::ostringstream message;
      message << "at t = " << current_time << " s, step " << step_number
              << ": runaway energy: the kinetic energy " << kinetic
              << " J is more than " << energy_growth_limit
              << " times what can have been supplied (" << budget
              << " J; Simulation/Energy growth limit): body '"
              << body_parameters[fastest_particle_body].name
              << "', a debris particle, field 'velocity' "
              << std::sqrt(fastest_particle) << " m/s";
      throw RunError(message.str());
    }
    // Which node: the fastest one on any rank.
    struct Fastest
    {
      double       speed;
      unsigned int body, node;
    } mine{std::sqrt(fastest),
           solid.n_owned_nodes() > 0 ? solid.node_body[fastest_node] : 0,
           static_cast<unsigned int>(solid.n_owned_nodes() > 0
                                       ? solid.global_node_index(fastest_node)
                                       : 0)};
    Fastest worst = mine;
    for (const Fastest &f :
         all_gather_records(communicator, std::vector<Fastest>{mine}))
      if (!(f.speed <= worst.speed))
        worst = f;
    std::ostringstream message;
    message << "at t = " << current_time << " s, step " << step_number
            << ": runaway energy: the kinetic energy " << kinetic
            << " J is more than " << energy_growth_limit
            << " times what the initial energy, gravity and the prescribed "
               "velocities can have supplied ("
            << budget << " J; Simulation/Energy growth limit): body '"
            << body_parameters[worst.body].name << "', node " << worst.node
            << ", field 'velocity' " << worst.speed << " m/s";
    throw RunError(message.str());
  }

  Simulator::Balance
  Simulator::balance() const
  {
    const SolidModel &solid = *solid_model;
    Balance           b;
    // The leapfrog conserves (for a linear system and a constant step)
    // v_{n-1/2} M v_{n+1/2} / 2 + x_n K x_n / 2, not the kinetic energy of
    // an interpolated v_n: the high-frequency modes near the stability limit
    // would otherwise show as a spurious energy error. The update to
    // v_{n+1/2} is predicted without the velocity constraints.
    const double step    = average_step();
    double       kinetic = 0, gravity_work = 0;
    for (unsigned int i = 0; i < 3 * solid.n_owned_nodes(); ++i)
    {
      const double m     = solid.mass.local_element(i);
      const double v_old = solid.velocity.local_element(i);
      const double v_new
        = v_old + step * solid.force.local_element(i) * solid.inverse_mass[i];
      kinetic += 0.5 * m * v_old * v_new;
      b.momentum[i % 3] += 0.5 * m * (v_old + v_new);
      gravity_work
        += m * gravity[i % 3]
           * (solid.position.local_element(i) - solid.reference_position[i]);
    }
    double work = 0;
    for (const double w : solid.stress_work)
      work += w;
    b.kinetic_energy = Utilities::MPI::sum(kinetic, communicator);
    for (unsigned int d = 0; d < 3; ++d)
      b.momentum[d] = Utilities::MPI::sum(b.momentum[d], communicator);
    b.strain_energy
      = Utilities::MPI::sum(work, communicator) + initial_strain_energy;
    b.external_work = Utilities::MPI::sum(gravity_work, communicator)
                      + constraints.work(solid);
    const Ground::Report contact = ground.report(solid);
    b.contact_energy             = contact.spring_energy;
    b.friction_work              = contact.friction_work;
    b.max_penetration            = contact.max_penetration;
    b.mesh_mass                  = solid.mesh_mass();

    if (debris_cloud)
    {
      const Debris::Report d = debris_cloud->report(gravity, ground, step);
      b.kinetic_energy += d.kinetic_energy;
      b.external_work += d.gravity_work;
      b.contact_energy += d.spring_energy;
      b.friction_work += d.friction_work;
      b.max_penetration = std::max(b.max_penetration, d.max_penetration);
      b.momentum += d.momentum;
      b.particle_mass           = d.mass;
      b.n_particles             = d.n_particles;
      b.n_lost_particles        = d.n_lost;
      b.lost_particle_mass      = d.lost_mass;
      b.debris_interaction_work = d.interaction_work;
      b.conversion_loss
        = Utilities::MPI::sum(fracture_model->conversion_loss(), communicator)
          + d.birth_contact_loss + conversion_contact_loss;
    }

    if (boundary_surface)
    {
      const SurfaceContact::Report c = surface_contact.report(communicator);
      b.contact_energy += c.spring_energy;
      b.friction_work += c.dissipated;
      b.max_penetration       = std::max(b.max_penetration, c.max_penetration);
      b.surface_contact_force = c.normal_force;
    }

    // The debris' interaction forces and the conversions are sources and
    // sinks the ledger lists (doc/debris.md).
    const double total = b.kinetic_energy + b.strain_energy;
    const double error = total + b.contact_energy - initial_energy
                         - b.external_work - b.friction_work
                         - b.debris_interaction_work + b.conversion_loss;
    const double scale = std::max({std::abs(initial_energy),
                                   std::abs(total),
                                   std::abs(b.external_work),
                                   1e-300});
    b.relative_error   = error / scale;
    return b;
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

  bool
  Simulator::advance()
  {
    using Part = TimerOutput::Scope;
    double stable;
    {
      const Part part(timer, "internal forces");
      stable = compute_internal_forces();
    }
    {
      const Part part(timer, "fracture");
      fail_and_convert();
    }
    if (debris_cloud)
    {
      const Part part(timer, "debris forces");
      stable = std::min(stable,
                        debris_cloud->compute_interaction_forces(current_time));
    }
    // When every element has failed nothing limits the step; the nodes
    // keep the last step rather than leap to the end time.
    if (stable == std::numeric_limits<double>::max() && last_stable > 0)
      stable = last_stable;
    last_stable = stable;
    if (step_number == 0)
    {
      ground.initialize(*solid_model, cfl_factor * stable);
      first_step = cfl_factor * std::min(stable, ground.stable_time_step());
    }
    next_step = next_time_step(stable);
    {
      const Part part(timer, "body and ground forces");
      add_body_forces();
    }
    {
      const Part part(timer, "surface contact");
      add_surface_contact_forces();
    }
    {
      const Part part(timer, "body and ground forces");
      add_ground_forces();
    }

    const bool at_end = current_time >= end_time * (1 - 1e-12)
                        || (max_steps > 0 && step_number >= max_steps);
    const bool frame_due
      = frame_interval > 0
        && current_time >= next_frame * frame_interval * (1 - 1e-12);
    if (frame_due || at_end || step_number == 0)
    {
      const Part part(timer, "output");
      write_frame();
    }
    if (at_end)
      return false;
    {
      const Part part(timer, "integration");
      integrate_nodes();
    }
    // Contact's share of the step includes the charging of its work.
    {
      const Part part(timer, "surface contact");
      charge_contact_work();
    }
    {
      const Part part(timer, "integration");
      finish_step();
    }
    print_progress(false);
    return true;
  }

  void
  Simulator::run()
  {
    wall_timer.restart();
    while (advance())
      if (!checkpoint_if_due())
        return;
    print_progress(true);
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

    if (test_summary && Utilities::MPI::this_mpi_process(communicator) == 0)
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
  }
} // namespace hyfrac
