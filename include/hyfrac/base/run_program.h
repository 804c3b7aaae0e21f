#ifndef hyfrac_base_run_program_h
#define hyfrac_base_run_program_h

#include <string>
#include <vector>

namespace hyfrac
{
  /**
   * Runs the program @p arguments[0] (found on PATH) with the arguments
   * @p arguments[1...], and waits for it. No shell is involved: every
   * argument reaches the program as it is, whatever characters it holds
   * (quotes, spaces, semicolons, non-ASCII). Its standard output and error
   * go to @p log_file (created or truncated), its standard input is
   * /dev/null.
   *
   * Returns the program's exit status, or 128 + the signal that ended it.
   * Throws InputError naming the program if it cannot be started (not
   * installed, not executable) or @p log_file cannot be written.
   */
  int
  run_program(const std::vector<std::string> &arguments,
              const std::string              &log_file);
} // namespace hyfrac

#endif
