#ifndef hyfrac_output_run_identity_h
#define hyfrac_output_run_identity_h

#include <mpi.h>
#include <string>

namespace hyfrac
{
  class CheckpointWriter;
  class CheckpointReader;

  /**
   * The identity of a run: a random 64-bit number drawn when a run starts
   * from the beginning, kept in the output directory's file "run-identity"
   * (moved aside with the rest of a run's files when the next run starts
   * afresh) and in every checkpoint the run writes. A resume refuses a
   * checkpoint whose identity is not the directory's: the frames,
   * snapshots and statistics there would belong to another run (a
   * checkpoint copied in from a run of the same scene by another binary or
   * on other ranks, or the directory's files replaced).
   */
  class RunIdentity
  {
  public:
    /// The file in an output directory.
    static constexpr const char *file_name = "run-identity";

    /// A new identity, the same on every rank of @p communicator, written
    /// by rank 0 into @p directory's file.
    static RunIdentity
    start(const std::string &directory, const MPI_Comm communicator);

    /// The identity @p directory's file names ("" if there is none).
    static RunIdentity
    of_directory(const std::string &directory);

    void
    save(CheckpointWriter &out) const;

    /// Reads the identity of a checkpoint; throws InputError naming
    /// @p checkpoint if it is not this one (or this one is unknown).
    void
    check(CheckpointReader  &in,
          const std::string &checkpoint,
          const std::string &directory) const;

    const std::string &
    text() const
    {
      return identity;
    }

  private:
    std::string identity; ///< 16 hexadecimal digits, or "" if unknown
  };
} // namespace hyfrac

#endif
