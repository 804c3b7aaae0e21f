#include <algorithm>
#include <deal.II/base/utilities.h>
#include <filesystem>
#include <fstream>
#include <hyfrac/base/atomic_file.h>
#include <hyfrac/base/checkpoint_archive.h>
#include <hyfrac/base/input_error.h>
#include <hyfrac/base/numbered_files.h>
#include <hyfrac/output/checkpoints.h>
#include <sstream>

namespace hyfrac
{
  using namespace dealii;

  namespace
  {
    std::string
    rank_file(const std::string &directory, const unsigned int rank)
    {
      return directory + "/rank-" + Utilities::int_to_string(rank, 4) + ".bin";
    }

    /// The checkpoints in @p directory, latest first.
    std::vector<std::pair<unsigned long, std::string>>
    listed(const std::string &directory)
    {
      auto found = numbered_files(directory, "step-", "");
      std::reverse(found.begin(), found.end());
      return found;
    }
  } // namespace

  Checkpoints::Checkpoints(const std::string &output_directory,
                           const MPI_Comm     communicator)
      : directory(output_directory + "/checkpoints")
      , communicator(communicator)
  {
  }

  std::string
  Checkpoints::write(const unsigned int                             step,
                     const std::function<void(CheckpointWriter &)> &save) const
  {
    const unsigned int rank    = Utilities::MPI::this_mpi_process(communicator);
    const unsigned int n_ranks = Utilities::MPI::n_mpi_processes(communicator);
    const std::string  name
      = directory + "/step-" + Utilities::int_to_string(step, 9);
    const std::string part = name + ".part";
    if (rank == 0)
    {
      std::filesystem::remove_all(part);
      std::filesystem::create_directories(part);
    }
    MPI_Barrier(communicator);
    CheckpointWriter out;
    save(out);
    write_file_atomically(rank_file(part, rank), out.contents());
    MPI_Barrier(communicator);
    if (rank == 0)
    {
      std::ostringstream complete;
      complete << "ranks " << n_ranks << "\nstep " << step << "\n";
      write_file_atomically(part + "/complete", complete.str());
      std::filesystem::remove_all(name);
      std::filesystem::rename(part, name);
      // The two latest stay: if the newest is unreadable, the one before.
      const auto all = listed(directory);
      for (std::size_t i = 2; i < all.size(); ++i)
        std::filesystem::remove_all(all[i].second);
    }
    MPI_Barrier(communicator);
    return name;
  }

  std::string
  Checkpoints::part(const std::string &checkpoint, const unsigned int rank)
  {
    return rank_file(checkpoint, rank);
  }

  std::string
  Checkpoints::latest_valid(std::string  &skipped,
                            unsigned int &other_ranks) const
  {
    const unsigned int n_ranks = Utilities::MPI::n_mpi_processes(communicator);
    std::string        chosen;
    skipped.clear();
    other_ranks = 0;
    if (Utilities::MPI::this_mpi_process(communicator) == 0)
      for (const auto &[step, path] : listed(directory))
      {
        std::ifstream complete(path + "/complete");
        std::string   word;
        unsigned int  ranks = 0;
        complete >> word >> ranks;
        std::string why;
        if (!complete || word != "ranks")
          why = "incomplete";
        else if (ranks != n_ranks)
        {
          why = "written by " + std::to_string(ranks) + " ranks, this run has "
                + std::to_string(n_ranks);
          ++other_ranks;
        }
        else
          for (unsigned int r = 0; r < n_ranks && why.empty(); ++r)
            if (!CheckpointReader::is_valid(rank_file(path, r)))
              why = rank_file(path, r) + " is cut short or corrupt";
        if (why.empty())
        {
          chosen = path;
          break;
        }
        skipped += (skipped.empty() ? "" : "; ") + path + ": " + why;
      }
    chosen      = Utilities::MPI::broadcast(communicator, chosen, 0);
    skipped     = Utilities::MPI::broadcast(communicator, skipped, 0);
    other_ranks = Utilities::MPI::broadcast(communicator, other_ranks, 0);
    return chosen;
  }

  void
  Checkpoints::read(const std::string                             &path,
                    const std::function<void(CheckpointReader &)> &load) const
  {
    CheckpointReader in(
      rank_file(path, Utilities::MPI::this_mpi_process(communicator)));
    load(in);
  }
} // namespace hyfrac
