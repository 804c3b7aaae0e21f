#ifndef hyfrac_output_snapshot_writer_h
#define hyfrac_output_snapshot_writer_h

#include <deal.II/base/mpi.h>
#include <deal.II/lac/la_parallel_vector.h>
#include <string>
#include <vector>

namespace hyfrac
{
  class SolidModel;
  struct ParticleCloud;

  /**
   * Writes the run's snapshots (Snapshot, one HDF5 file per frame, in
   * "<output directory>/snapshots/"): every rank sends its owned nodes and
   * elements, rank 0 writes the file in global numbering, so that a
   * snapshot does not depend on the number of ranks. A new run removes the
   * snapshots an earlier run left in the directory.
   */
  class SnapshotWriter
  {
  public:
    /// With @p fresh_start, removes the snapshots an earlier run left.
    SnapshotWriter(const std::string &directory,
                   const MPI_Comm     communicator,
                   const bool         fresh_start = true);

    /// Collective. @p velocity holds the nodal velocities at @p time;
    /// @p conversion_rule is "node", "element" or "none".
    void
    write(const SolidModel                                         &solid,
          const dealii::LinearAlgebra::distributed::Vector<double> &velocity,
          const ParticleCloud                                      *cloud,
          const std::vector<double> *particle_velocity,
          const std::string         &conversion_rule,
          const double               time,
          const unsigned int         step,
          const unsigned int         frame) const;

  private:
    std::string directory;
    MPI_Comm    communicator;
  };
} // namespace hyfrac

#endif
