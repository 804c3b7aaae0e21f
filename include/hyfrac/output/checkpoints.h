#ifndef hyfrac_output_checkpoints_h
#define hyfrac_output_checkpoints_h

#include <deal.II/base/mpi.h>
#include <functional>
#include <string>

namespace hyfrac
{
  class CheckpointWriter;
  class CheckpointReader;

  /**
   * The checkpoints of a run: "<output directory>/checkpoints/step-N/",
   * one file per rank (CheckpointWriter: named blocks, size and checksum at
   * the end) and a file "complete" that rank 0 writes last, after every
   * rank's file is in place. A checkpoint is first written as "step-N.part"
   * and renamed when complete, so a run killed while writing leaves the
   * previous checkpoint as the latest valid one; the two latest are kept.
   * A restart needs the same number of ranks (the state is per rank).
   */
  class Checkpoints
  {
  public:
    Checkpoints(const std::string &output_directory,
                const MPI_Comm     communicator);

    /// Collective: writes the state @p save puts, as checkpoint of step
    /// @p step; returns its directory.
    std::string
    write(const unsigned int                             step,
          const std::function<void(CheckpointWriter &)> &save) const;

    /// Collective: the directory of the latest valid checkpoint for this
    /// number of ranks, or empty (with the reason for each one skipped in
    /// @p skipped, and how many of them were written by another number of
    /// ranks in @p other_ranks).
    std::string
    latest_valid(std::string &skipped, unsigned int &other_ranks) const;

    /// The file of rank @p rank's part of the checkpoint @p checkpoint.
    static std::string
    part(const std::string &checkpoint, const unsigned int rank);

    /// Collective: reads this rank's part of the checkpoint in
    /// @p directory with @p load.
    void
    read(const std::string                             &directory,
         const std::function<void(CheckpointReader &)> &load) const;

  private:
    std::string directory;
    MPI_Comm    communicator;
  };
} // namespace hyfrac

#endif
