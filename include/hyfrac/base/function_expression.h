#ifndef hyfrac_base_function_expression_h
#define hyfrac_base_function_expression_h

#include <string>

namespace hyfrac
{
  /**
   * What is wrong with @p expressions (';'-separated, one per component) as
   * a deal.II FunctionParser of the variables @p variables ("x,y,z" or
   * "x,y,z,t" with @p time_dependent), with the constant pi: the parser's
   * reason on one line, or an empty string if they parse. The expressions
   * are evaluated once (deal.II parses on first use), at the origin and
   * t = 0, with the parser's own printing to std::cerr held back: a user
   * sees one line naming the parameter, not the parser's dump.
   */
  std::string
  function_expression_error(const std::string &variables,
                            const std::string &expressions,
                            const bool         time_dependent);
} // namespace hyfrac

#endif
