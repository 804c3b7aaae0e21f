#ifndef hyfrac_base_parameter_file_h
#define hyfrac_base_parameter_file_h

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/point.h>
#include <deal.II/base/tensor.h>
#include <string>
#include <vector>

namespace hyfrac
{
  /**
   * The input file of a run, and the helpers every module uses to read and
   * check its parameters.
   *
   * deal.II's ParameterHandler checks syntax and patterns and names the line
   * itself; the checks only the physics can make (a Poisson's ratio of 0.5,
   * an upper box corner below the lower one) go through error(), which finds
   * the line of the entry in the file so the message names file, line and
   * parameter alike.
   */
  class ParameterFile
  {
  public:
    /// An empty name stands for "no file" (defaults only).
    explicit ParameterFile(const std::string &file_name = "");

    /// Parses the file into @p prm; a deal.II parse error becomes an
    /// InputError with a one-line message.
    void
    parse(dealii::ParameterHandler &prm, const bool skip_undefined) const;

    /// Throws an InputError naming file, line and the entry @p entry of the
    /// subsection @p path.
    [[noreturn]] void
    error(const std::vector<std::string> &path,
          const std::string              &entry,
          const std::string              &what) const;

    /// The line number of "set @p entry" inside the subsection @p path, or
    /// 0 if the file does not set it (the default was used).
    unsigned int
    line_of(const std::vector<std::string> &path,
            const std::string              &entry) const;

    const std::string &
    name() const
    {
      return file_name;
    }

    /// A comma-separated list of exactly three numbers.
    static dealii::Tensor<1, 3>
    get_vector(const dealii::ParameterHandler &prm, const std::string &entry);

  private:
    std::string file_name;
  };

  /// Collapses runs of white space (deal.II's messages are multi-line).
  std::string
  one_line(const std::string &text);

  /// The pattern of a three-component vector entry.
  dealii::Patterns::List
  vector_pattern();
} // namespace hyfrac

#endif
