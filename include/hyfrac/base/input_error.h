#ifndef hyfrac_base_input_error_h
#define hyfrac_base_input_error_h

#include <stdexcept>
#include <string>

namespace hyfrac
{
  /**
   * The one exception type for bad input: a malformed or contradictory
   * parameter file, a missing or broken mesh, unphysical parameters, an
   * inverted element. Its message is a single line that names the file,
   * the parameter or the element; main() prints it and exits non-zero.
   */
  class InputError : public std::runtime_error
  {
  public:
    explicit InputError(const std::string &message)
        : std::runtime_error(message)
    {
    }
  };

  /**
   * A failure of the computation itself (NaN, an element turned inside
   * out, a collapsing time step); its message names time, step, body,
   * element and field.
   */
  class RunError : public std::runtime_error
  {
  public:
    explicit RunError(const std::string &message)
        : std::runtime_error(message)
    {
    }
  };
} // namespace hyfrac

#endif
