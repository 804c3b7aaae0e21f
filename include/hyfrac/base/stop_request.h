#ifndef hyfrac_base_stop_request_h
#define hyfrac_base_stop_request_h

namespace hyfrac
{
  /**
   * SIGTERM and SIGINT (a batch system's time limit, Ctrl-C) ask a run to
   * stop at the end of the current step, after writing a checkpoint,
   * instead of killing it mid-write; so does SIGUSR1, which OpenMPI's
   * mpirun forwards to the ranks (it answers SIGTERM by killing them).
   * Repeated signals do not cut the stop short (SIGKILL ends a run at
   * once).
   */
  void
  install_stop_handlers();

  /// The signal that asked to stop, or 0.
  int
  stop_signal();
} // namespace hyfrac

#endif
