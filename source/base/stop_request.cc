#include <csignal>
#include <hyfrac/base/stop_request.h>

namespace hyfrac
{
  namespace
  {
    volatile std::sig_atomic_t requested = 0;

    // The first signal is the one reported. A repeated one changes nothing:
    // timeout(1) sends its signal to the process and then to its group, and
    // a stop cut short would lose the checkpoint it is writing (SIGKILL ends
    // a run at once).
    extern "C" void
    handle_stop(const int signal)
    {
      if (requested == 0)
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
