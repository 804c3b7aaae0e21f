#include <deal.II/base/mpi.h>
#include <fstream>
#include <hyfrac/base/atomic_file.h>
#include <hyfrac/base/checkpoint_archive.h>
#include <hyfrac/base/input_error.h>
#include <hyfrac/output/run_identity.h>
#include <iomanip>
#include <random>
#include <sstream>

namespace hyfrac
{
  using namespace dealii;

  RunIdentity
  RunIdentity::start(const std::string &directory, const MPI_Comm communicator)
  {
    RunIdentity run;
    if (Utilities::MPI::this_mpi_process(communicator) == 0)
    {
      std::random_device  device;
      const std::uint64_t number
        = (std::uint64_t(device()) << 32) ^ std::uint64_t(device());
      std::ostringstream hex;
      hex << std::hex << std::setw(16) << std::setfill('0') << number;
      run.identity = hex.str();
      write_file_atomically(directory + "/" + file_name, run.identity + "\n");
    }
    run.identity = Utilities::MPI::broadcast(communicator, run.identity, 0);
    return run;
  }

  RunIdentity
  RunIdentity::of_directory(const std::string &directory)
  {
    RunIdentity   run;
    std::ifstream in(directory + "/" + file_name);
    in >> run.identity;
    return run;
  }

  void
  RunIdentity::save(CheckpointWriter &out) const
  {
    out.put_strings("run/identity", {identity});
  }

  void
  RunIdentity::check(CheckpointReader  &in,
                     const std::string &checkpoint,
                     const std::string &directory) const
  {
    const std::string remedy
      = " (set Checkpoints/Resume computation = false to start afresh; the "
        "directory's files are then moved aside)";
    if (in.next_block() != "run/identity")
      throw InputError(checkpoint
                       + ": written by an earlier hyfrac, without the run's "
                         "identity"
                       + remedy);
    std::vector<std::string> theirs;
    in.get_strings("run/identity", theirs);
    const std::string there = theirs.empty() ? "" : theirs[0];
    if (identity.empty())
      throw InputError(checkpoint + ": of run " + there + ", but " + directory
                       + "/" + file_name
                       + " is missing, so the directory's frames and "
                         "statistics cannot be told to be of that run"
                       + remedy);
    if (there != identity)
      throw InputError(checkpoint + ": of run " + there + ", but " + directory
                       + "/" + file_name + " says its files are of run "
                       + identity + " (a checkpoint of another run?)" + remedy);
  }
} // namespace hyfrac
