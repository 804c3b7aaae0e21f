#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <filesystem>
#include <hyfrac/base/atomic_file.h>
#include <hyfrac/base/input_error.h>
#include <hyfrac/base/numbered_files.h>
#include <hyfrac/output/snapshot.h>
#include <hyfrac/output/vtu_writer.h>
#include <hyfrac/surface/fragment_mesh.h>
#include <hyfrac/surface/reconstruction.h>
#include <iomanip>
#include <mutex>
#include <sstream>
#include <thread>

namespace hyfrac
{
  namespace
  {
    using Clock = std::chrono::steady_clock;

    double
    seconds_since(const Clock::time_point start)
    {
      return std::chrono::duration<double>(Clock::now() - start).count();
    }

    std::string
    frame_name(const std::string &stem, const unsigned int frame)
    {
      char name[64];
      std::snprintf(name, sizeof(name), "%s-%05u", stem.c_str(), frame);
      return name;
    }

    double
    mean_edge(const Snapshot &s)
    {
      double      sum = 0;
      const auto &x   = s.node_reference_position;
      const auto &c   = s.cell_nodes;
      for (std::size_t e = 0; e < s.n_cells(); ++e)
        for (unsigned int i = 0; i < 4; ++i)
          for (unsigned int j = i + 1; j < 4; ++j)
          {
            double l2 = 0;
            for (unsigned int d = 0; d < 3; ++d)
              l2 += std::pow(x[3 * c[4 * e + i] + d] - x[3 * c[4 * e + j] + d],
                             2);
            sum += std::sqrt(l2);
          }
      return s.n_cells() > 0 ? sum / (6 * s.n_cells()) : 0;
    }

    std::string
    ply_contents(const FragmentSurfaces &f)
    {
      std::ostringstream header;
      header << "ply\nformat binary_little_endian 1.0\ncomment written by "
                "hyfrac-surface\nelement vertex "
             << f.point_damage.size()
             << "\nproperty float x\nproperty float y\nproperty float z\n"
                "property float damage\nelement face "
             << f.triangles.size()
             << "\nproperty list uchar int vertex_indices\nproperty int "
                "piece\nend_header\n";
      std::string out = header.str();
      const auto  put = [&out](const auto value)
      { out.append(reinterpret_cast<const char *>(&value), sizeof(value)); };
      for (std::size_t i = 0; i < f.point_damage.size(); ++i)
      {
        for (unsigned int d = 0; d < 3; ++d)
          put(static_cast<float>(f.points[3 * i + d]));
        put(static_cast<float>(f.point_damage[i]));
      }
      for (unsigned int p = 0; p < f.pieces.size(); ++p)
        for (const auto &t : f.piece_triangles(p))
        {
          put(static_cast<std::uint8_t>(3));
          for (const unsigned int v : t)
            put(static_cast<std::int32_t>(v));
          put(static_cast<std::int32_t>(p));
        }
      return out;
    }

    std::string
    obj_contents(const FragmentSurfaces &f)
    {
      std::ostringstream out;
      out << std::setprecision(9) << "# written by hyfrac-surface\n";
      for (std::size_t i = 0; i < f.point_damage.size(); ++i)
        out << "v " << f.points[3 * i] << ' ' << f.points[3 * i + 1] << ' '
            << f.points[3 * i + 2] << '\n';
      for (unsigned int p = 0; p < f.pieces.size(); ++p)
      {
        const auto &piece = f.pieces[p];
        out << "o "
            << (piece.kind == FragmentSurfaces::Piece::Kind::particle
                  ? "particle_"
                  : "body_")
            << piece.origin << '\n';
        for (const auto &t : f.piece_triangles(p))
          out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
      }
      return out.str();
    }

    std::string
    vtu_contents_of(const FragmentSurfaces &f)
    {
      VtuField damage{"damage", 1, f.point_damage};
      VtuField piece{"piece", 1, {}}, kind{"kind", 1, {}},
        origin{"origin", 1, {}}, body{"body", 1, {}};
      for (unsigned int p = 0; p < f.pieces.size(); ++p)
        for (unsigned int t = 0; t < f.pieces[p].n_triangles; ++t)
        {
          piece.values.push_back(p);
          kind.values.push_back(static_cast<double>(f.pieces[p].kind));
          origin.values.push_back(f.pieces[p].origin);
          body.values.push_back(f.pieces[p].body);
        }
      return vtu_triangle_contents(f.points,
                                   f.triangles,
                                   {damage},
                                   {piece, kind, origin, body});
    }

    /// The snapshot files of @p snapshot_directory by frame; throws
    /// InputError if there are none.
    auto
    snapshot_files(const std::string &snapshot_directory)
    {
      if (!std::filesystem::is_directory(snapshot_directory))
        throw InputError(snapshot_directory
                         + ": no snapshots (run the scene with Output/Write "
                           "snapshots = true)");
      auto files = Snapshot::list(snapshot_directory);
      if (files.empty())
        throw InputError(snapshot_directory + ": no snapshot files in it");
      return files;
    }

    /**
     * Calls @p work(i) for i in [0, @p n) on up to @p n_threads threads
     * (this one included), each i once; the first exception thrown stops
     * the others from taking new items and is rethrown here.
     */
    template <class Work>
    void
    in_threads(const std::size_t n, const unsigned int n_threads, Work &&work)
    {
      std::atomic<std::size_t> next{0};
      std::exception_ptr       failure;
      std::mutex               failure_mutex;
      const auto               take = [&]()
      {
        for (std::size_t i = next++; i < n; i = next++)
          try
          {
            work(i);
          }
          catch (...)
          {
            const std::lock_guard<std::mutex> lock(failure_mutex);
            if (!failure)
              failure = std::current_exception();
            next = n;
          }
      };
      std::vector<std::thread> threads;
      for (unsigned int t = 1; t < n_threads; ++t)
        threads.emplace_back(take);
      take();
      for (auto &t : threads)
        t.join();
      if (failure)
        std::rethrow_exception(failure);
    }

    /// The pieces, particles and checks of one frame's surfaces.
    void
    count_pieces(const FragmentSurfaces       &raw,
                 const ProcessedSurfaces      &processed,
                 Reconstruction::FrameSummary &summary)
    {
      summary.triangles_split      = processed.triangles_before;
      summary.triangles_simplified = processed.triangles_after;
      summary.split_cases          = raw.split_cases;
      for (unsigned int p = 0; p < raw.pieces.size(); ++p)
      {
        const bool particle
          = raw.pieces[p].kind == FragmentSurfaces::Piece::Kind::particle;
        summary.particles += particle;
        if (particle)
          summary.particle_triangles += raw.pieces[p].n_triangles;
        summary.body_pieces += !particle;
        summary.not_closed += !processed.checks[p].closed;
        summary.not_manifold += !processed.checks[p].manifold;
        summary.volume += processed.checks[p].volume;
      }
    }

    /// The ParaView series of every surface file in @p out_directory, this
    /// run's and earlier ones', at the time of its snapshot.
    std::string
    series_contents(const std::string &out_directory,
                    const std::string &snapshot_directory)
    {
      const auto series = numbered_files(out_directory, "surface-", ".vtu");
      std::ostringstream pvd;
      pvd << std::setprecision(12)
          << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" "
             "version=\"0.1\">\n<Collection>\n";
      for (const auto &[frame, path] : series)
      {
        const std::string name = std::filesystem::path(path).filename();
        const std::string snapshot
          = snapshot_directory + "/" + frame_name("snapshot", frame) + ".h5";
        if (!std::filesystem::exists(snapshot))
          continue;
        pvd << "  <DataSet timestep=\"" << Snapshot::read_time(snapshot)
            << "\" part=\"0\" file=\"surfaces/" << name << "\"/>\n";
      }
      pvd << "</Collection>\n</VTKFile>\n";
      return pvd.str();
    }

    /// surfaces/log.txt: one line per frame.
    std::string
    log_contents(const std::vector<Reconstruction::FrameSummary> &summaries)
    {
      std::ostringstream log;
      log << "# frame time(s) body_pieces particles triangles_split "
             "triangles_simplified cases(whole,3-1,2-2,2-1-1,1-1-1-1) "
             "not_closed not_manifold volume(m^3) split(s) process(s) "
             "total(s) triangles_per_particle\n";
      for (const auto &s : summaries)
        log << s.frame << ' ' << std::setprecision(9) << s.time << ' '
            << s.body_pieces << ' ' << s.particles << ' ' << s.triangles_split
            << ' ' << s.triangles_simplified << ' ' << s.split_cases[0] << ','
            << s.split_cases[1] << ',' << s.split_cases[2] << ','
            << s.split_cases[3] << ',' << s.split_cases[4] << ' '
            << s.not_closed << ' ' << s.not_manifold << ' ' << s.volume << ' '
            << std::setprecision(4) << s.seconds_split << ' '
            << s.seconds_process << ' ' << s.seconds_total << ' '
            << (s.particles > 0 ? double(s.particle_triangles) / s.particles
                                : 0)
            << '\n';
      return log.str();
    }
  } // namespace

  Reconstruction::Reconstruction(const std::string       &output_directory,
                                 const SurfaceParameters &parameters)
      : directory(output_directory)
      , parameters(parameters)
  {
  }

  void
  Reconstruction::note_gaps(
    const std::vector<std::pair<unsigned long, std::string>> &files,
    const unsigned int                                        from,
    const unsigned int                                        to)
  {
    // files is in increasing frame order.
    unsigned long expected = from;
    for (const auto &file : files)
    {
      const auto frame = file.first;
      if (frame < from)
        continue;
      const auto end = std::min<unsigned long>(frame, to + 1ul);
      if (end > expected)
        notes.push_back(
          "snapshot" + std::string(end - expected > 1 ? "s " : " ")
          + std::to_string(expected)
          + (end - expected > 1 ? " to " + std::to_string(end - 1) : "")
          + " missing from " + directory + "/snapshots: skipped"
          + (parameters.split_mode == SplitPoints::Mode::damage
               ? " (the split points come from the frames there are)"
               : ""));
      if (frame > to)
        return;
      expected = frame + 1;
    }
  }

  std::vector<Reconstruction::FrameSummary>
  Reconstruction::run()
  {
    const std::string  snapshot_directory = directory + "/snapshots";
    const auto         files              = snapshot_files(snapshot_directory);
    const unsigned int last_available     = files.back().first;
    const unsigned int last
      = parameters.last_frame < 0 ? last_available : parameters.last_frame;
    if (last > last_available || parameters.first_frame > last)
      throw InputError("Surface reconstruction: frames "
                       + std::to_string(parameters.first_frame) + " to "
                       + std::to_string(last) + " asked for, the snapshots in "
                       + snapshot_directory + " go from "
                       + std::to_string(files[0].first) + " to "
                       + std::to_string(last_available));

    const Snapshot first = Snapshot::read(files[0].second);
    const TetMesh  mesh(first);
    const double   edge = mean_edge(first);
    SplitPoints    split(parameters.split_mode, parameters.damage_threshold);
    const auto     check_mesh = [&](const Snapshot &s, const std::string &f)
    {
      if (!mesh.matches(s))
        throw InputError(f + ": its mesh is not the one of " + files[0].second
                         + " (snapshots of different runs?)");
    };
    note_gaps(files,
              parameters.split_mode == SplitPoints::Mode::damage
                ? files[0].first
                : parameters.first_frame,
              last);
    std::vector<std::string> wanted;
    for (const auto &[frame, f] : files)
    {
      if (frame > last)
        break;
      // The split points are fixed when an edge first fails: every frame
      // up to the last one counts, in order.
      if (parameters.split_mode == SplitPoints::Mode::damage)
      {
        const Snapshot s = f == files[0].second ? first : Snapshot::read(f);
        check_mesh(s, f);
        split.record(s, mesh);
      }
      if (frame >= parameters.first_frame)
        wanted.push_back(f);
    }

    if (wanted.empty())
      throw InputError("Surface reconstruction: frames "
                       + std::to_string(parameters.first_frame) + " to "
                       + std::to_string(last) + " asked for, but "
                       + snapshot_directory
                       + " holds no snapshot in that range");

    const std::string out_directory = directory + "/surfaces";
    std::filesystem::create_directories(out_directory);
    SurfaceProcessing processing;
    processing.simplification_length = parameters.simplification_length * edge;
    processing.feature_angle         = parameters.feature_angle;
    processing.smoothing_iterations  = parameters.smoothing_iterations;

    std::vector<FrameSummary> summaries(wanted.size());
    const auto                surface_frame = [&](const std::size_t i)
    {
      const Clock::time_point start = Clock::now();
      const Snapshot          s     = Snapshot::read(wanted[i]);
      check_mesh(s, wanted[i]);
      FrameSummary &summary = summaries[i];
      summary.frame         = s.frame;
      summary.time          = s.time;

      const Clock::time_point split_start   = Clock::now();
      const FragmentSurfaces  raw           = split_tetrahedra(s, mesh, split);
      summary.seconds_split                 = seconds_since(split_start);
      const Clock::time_point process_start = Clock::now();
      const ProcessedSurfaces processed = process_fragments(raw, processing);
      summary.seconds_process           = seconds_since(process_start);
      count_pieces(raw, processed, summary);

      const std::string stem
        = out_directory + "/" + frame_name("surface", s.frame);
      const FragmentSurfaces &f = processed.surfaces;
      if (parameters.write_vtu)
        write_file_atomically(stem + ".vtu", vtu_contents_of(f));
      if (parameters.write_ply)
        write_file_atomically(stem + ".ply", ply_contents(f));
      if (parameters.write_obj)
        write_file_atomically(stem + ".obj", obj_contents(f));
      summary.seconds_total = seconds_since(start);
    };
    const unsigned int threads = parameters.threads > 0
                                   ? parameters.threads
                                   : std::thread::hardware_concurrency();
    in_threads(wanted.size(),
               std::max(1u, std::min<unsigned int>(threads, wanted.size())),
               surface_frame);

    if (parameters.write_vtu)
      write_file_atomically(directory + "/surfaces.pvd",
                            series_contents(out_directory, snapshot_directory));
    write_file_atomically(out_directory + "/log.txt", log_contents(summaries));
    return summaries;
  }
} // namespace hyfrac
