#ifndef hyfrac_output_snapshot_h
#define hyfrac_output_snapshot_h

#include <string>
#include <utility>
#include <vector>

namespace hyfrac
{
  /**
   * Everything the surface reconstruction needs from one frame of a run,
   * in global numbering, as written to and read from an HDF5 file
   * ("<output directory>/snapshots/snapshot-NNNNN.h5", one per frame).
   *
   * The file is self-contained: the reference mesh comes with every frame,
   * so any frame can be processed alone, in any order, in parallel. Layout
   * (format version 1; doc/snapshots.md lists every dataset with its unit):
   *
   *   /           attributes format = "hyfrac snapshot", version, time,
   *               step, frame, conversion rule ("node", "element" or "none")
   *   /nodes      reference_position, position, velocity (N x 3), damage,
   *               body (N)
   *   /cells      nodes (E x 4, global node indices), body, failed, damage
   *   /particles  origin (the node, or the cell with the element rule),
   *               body, position, velocity, reference_position,
   *               birth_position (P x 3), birth_frame (P x 9), birth_time,
   *               mass, volume, radius, pressure, damage (P)
   *   /merged     origin, into: births that joined the particle whose
   *               origin is "into"
   *
   * A reader checks the format, the version and that every array has the
   * size its group implies, and names the file and the dataset otherwise.
   * Version 1 is what the reconstruction reads; checkpoints (a later
   * version) add the state that a restart needs to the same layout.
   */
  struct Snapshot
  {
    static constexpr unsigned int format_version = 1;

    double       time            = 0;
    unsigned int step            = 0;
    unsigned int frame           = 0;
    std::string  conversion_rule = "none";

    std::vector<double>       node_reference_position;
    std::vector<double>       node_position;
    std::vector<double>       node_velocity;
    std::vector<double>       node_damage;
    std::vector<unsigned int> node_body;

    std::vector<unsigned int> cell_nodes;
    std::vector<unsigned int> cell_body;
    std::vector<unsigned int> cell_failed;
    std::vector<double>       cell_damage;

    std::vector<unsigned int> particle_origin;
    std::vector<unsigned int> particle_body;
    std::vector<double>       particle_position;
    std::vector<double>       particle_velocity;
    std::vector<double>       particle_reference_position;
    std::vector<double>       particle_birth_position;
    std::vector<double>       particle_birth_frame;
    std::vector<double>       particle_birth_time;
    std::vector<double>       particle_mass;
    std::vector<double>       particle_volume;
    std::vector<double>       particle_radius;
    std::vector<double>       particle_pressure;
    std::vector<double>       particle_damage;

    std::vector<unsigned int> merged_origin;
    std::vector<unsigned int> merged_into;

    std::size_t
    n_nodes() const
    {
      return node_body.size();
    }
    std::size_t
    n_cells() const
    {
      return cell_body.size();
    }
    std::size_t
    n_particles() const
    {
      return particle_origin.size();
    }

    /// Writes the file atomically (a ".part" file renamed when complete).
    void
    write(const std::string &file_name) const;

    /// Reads @p file_name; throws InputError naming the file and what is
    /// wrong with it.
    static Snapshot
    read(const std::string &file_name);

    /// The time of the snapshot in @p file_name, from its attributes only.
    static double
    read_time(const std::string &file_name);

    /// The snapshot files in @p directory as (frame, path), in frame
    /// order.
    static std::vector<std::pair<unsigned long, std::string>>
    list(const std::string &directory);
  };
} // namespace hyfrac

#endif
