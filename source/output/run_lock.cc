#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <hyfrac/base/input_error.h>
#include <hyfrac/output/run_lock.h>
#include <sys/file.h>
#include <unistd.h>

namespace hyfrac
{
  namespace
  {
    /// The holder the lock file names ("host pid"), or "" if unreadable.
    std::string
    holder_of(const int descriptor)
    {
      char          text[256] = {};
      const ssize_t n         = ::pread(descriptor, text, sizeof(text) - 1, 0);
      std::string   holder(text, n > 0 ? n : 0);
      while (!holder.empty() && (holder.back() == '\n' || holder.back() == 0))
        holder.pop_back();
      return holder;
    }

    /// Rank 0's attempt: "" if the lock is held now, else why not.
    std::string
    try_lock(const std::string &directory, int &descriptor)
    {
      std::error_code error;
      std::filesystem::create_directories(directory, error);
      if (error)
        return directory + ": cannot create the output directory ("
               + error.message() + ")";
      const std::string file = directory + "/.hyfrac.lock";
      descriptor = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
      if (descriptor < 0)
        return file + ": cannot open the run's lock file ("
               + std::strerror(errno) + ")";
      if (::flock(descriptor, LOCK_EX | LOCK_NB) != 0)
      {
        const int         why    = errno;
        const std::string holder = holder_of(descriptor);
        ::close(descriptor);
        descriptor = -1;
        if (why == EWOULDBLOCK)
          return directory + ": another hyfrac run is writing there"
                 + (holder.empty() ? std::string()
                                   : " (host and process " + holder + ")")
                 + "; wait for it to end or set another Output/Directory";
        return file + ": cannot lock the run's lock file (" + std::strerror(why)
               + ")";
      }
      char host[256] = {};
      ::gethostname(host, sizeof(host) - 1);
      const std::string me
        = std::string(host) + " " + std::to_string(::getpid()) + "\n";
      if (::ftruncate(descriptor, 0) != 0
          || ::pwrite(descriptor, me.data(), me.size(), 0)
               != static_cast<ssize_t>(me.size()))
        return file + ": cannot write the run's lock file ("
               + std::strerror(errno) + ")";
      return "";
    }
  } // namespace

  RunLock::RunLock(const std::string &directory, const MPI_Comm communicator)
  {
    std::string why;
    if (dealii::Utilities::MPI::this_mpi_process(communicator) == 0)
      why = try_lock(directory, descriptor);
    why = dealii::Utilities::MPI::broadcast(communicator, why, 0);
    if (!why.empty())
      throw InputError(why);
  }

  RunLock::~RunLock()
  {
    if (descriptor >= 0)
      ::close(descriptor); // releases the lock
  }
} // namespace hyfrac
