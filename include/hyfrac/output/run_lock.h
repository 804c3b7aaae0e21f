#ifndef hyfrac_output_run_lock_h
#define hyfrac_output_run_lock_h

#include <deal.II/base/mpi.h>
#include <string>

namespace hyfrac
{
  /**
   * One run per output directory: an advisory lock (flock) on
   * "<directory>/.hyfrac.lock", taken by rank 0 before the run writes
   * anything there and held until the run ends (the process exits or the
   * lock is destroyed). The file names the holder (host and process id).
   *
   * A second run into the same directory gets, on every rank, an
   * InputError naming the directory and the holder. The file itself is
   * left in place: removing it while another process waits on it would let
   * two runs hold locks on different files of the same name.
   */
  class RunLock
  {
  public:
    RunLock(const std::string &directory, const MPI_Comm communicator);
    ~RunLock();

    RunLock(const RunLock &) = delete;
    RunLock &
    operator=(const RunLock &)
      = delete;

  private:
    int descriptor = -1; ///< rank 0's open lock file, -1 elsewhere
  };
} // namespace hyfrac

#endif
