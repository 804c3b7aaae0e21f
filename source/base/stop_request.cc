#include <csignal>
#include <hyfrac/base/stop_request.h>

namespace hyfrac
{
  namespace
  {
    volatile std::sig_atomic_t requested = 0;

    extern "C" void
    handle_stop(const int signal)
    {
      if (requested != 0)
      {
        // Asked twice: the default action, now.
        std::signal(signal, SIG_DFL);
        std::raise(signal);
        return;
      }
      requested = signal;
    }
  } // namespace

  void
  install_stop_handlers()
  {
    std::signal(SIGTERM, handle_stop);
    std::signal(SIGINT, handle_stop);
    // OpenMPI's mpirun passes SIGUSR1 on to the ranks untouched (SIGTERM it
    // follows with SIGKILL before a checkpoint could be written).
    std::signal(SIGUSR1, handle_stop);
  }

  int
  stop_signal()
  {
    return requested;
  }
} // namespace hyfrac
