#include <cmath>
#include <deal.II/base/function_parser.h>
#include <deal.II/base/utilities.h>
#include <deal.II/lac/vector.h>
#include <hyfrac/base/function_expression.h>
#include <hyfrac/base/parameter_file.h>
#include <iostream>
#include <sstream>

namespace hyfrac
{
  using namespace dealii;

  namespace
  {
    /// Sends std::cerr to a string for its lifetime.
    class HeldBackErrors
    {
    public:
      HeldBackErrors()
          : saved(std::cerr.rdbuf(held.rdbuf()))
      {
      }
      ~HeldBackErrors()
      {
        std::cerr.rdbuf(saved);
      }

    private:
      std::ostringstream held;
      std::streambuf    *saved;
    };

    /// The parser's own reason from deal.II's "Parsing Error at Column
    /// ... The parser said: ..." text, else the text itself.
    std::string
    reason(const std::string &text)
    {
      const std::string said = "The parser said:";
      const auto        at   = text.find(said);
      return one_line(at == std::string::npos ? text
                                              : text.substr(at + said.size()));
    }
  } // namespace

  std::string
  function_expression_error(const std::string &variables,
                            const std::string &expressions,
                            const bool         time_dependent)
  {
    const unsigned int n
      = Utilities::split_string_list(expressions, ';').size();
    if (n == 0)
      return "no expression";
    HeldBackErrors held;
    try
    {
      FunctionParser<3> function(n);
      function.initialize(variables,
                          expressions,
                          {{"pi", M_PI}},
                          time_dependent);
      Vector<double> value(n);
      function.vector_value(Point<3>(), value);
    }
    catch (const ExceptionBase &e)
    {
      std::ostringstream info;
      e.print_info(info);
      return reason(info.str());
    }
    catch (const std::exception &e)
    {
      return reason(e.what());
    }
    return "";
  }
} // namespace hyfrac
