#include <deal.II/base/exceptions.h>
#include <deal.II/base/utilities.h>
#include <fstream>
#include <hyfrac/base/input_error.h>
#include <hyfrac/base/parameter_file.h>
#include <regex>
#include <sstream>

namespace hyfrac
{
  using namespace dealii;

  std::string
  one_line(const std::string &text)
  {
    std::string result;
    bool        in_space = false;
    for (const char c : text)
      if (std::isspace(static_cast<unsigned char>(c)))
        in_space = !result.empty();
      else
      {
        if (in_space)
          result += ' ';
        result += c;
        in_space = false;
      }
    return result;
  }

  Patterns::List
  vector_pattern()
  {
    return Patterns::List(Patterns::Double(), 3, 3, ",");
  }

  ParameterFile::ParameterFile(const std::string &file_name)
      : file_name(file_name)
  {
  }

  void
  ParameterFile::parse(ParameterHandler &prm, const bool skip_undefined) const
  {
    if (file_name.empty())
      return;
    {
      std::ifstream probe(file_name);
      if (!probe)
        throw InputError(file_name + ": cannot open the parameter file");
    }
    // deal.II says "Line <7> of file <a.prm>: ..." (sometimes without the
    // closing '>'); hyfrac says "a.prm:7: ..." like a compiler.
    const auto rephrase = [&](const std::string &text)
    {
      const std::string       message = one_line(text);
      static const std::regex located(
        R"(^Line <([0-9]+)> of file <[^:]*?>?: (.*)$)");
      std::smatch match;
      if (std::regex_match(message, match, located))
        return file_name + ":" + match[1].str() + ": " + match[2].str();
      return file_name + ": " + message;
    };
    try
    {
      prm.parse_input(file_name, "", skip_undefined);
    }
    catch (const ExceptionBase &e)
    {
      std::ostringstream info;
      e.print_info(info);
      throw InputError(rephrase(info.str()));
    }
    catch (const std::exception &e)
    {
      throw InputError(rephrase(e.what()));
    }
  }

  unsigned int
  ParameterFile::line_of(const std::vector<std::string> &path,
                         const std::string              &entry) const
  {
    std::ifstream in(file_name);
    if (!in)
      return 0;
    std::vector<std::string> current;
    std::string              line;
    for (unsigned int number = 1; std::getline(in, line); ++number)
    {
      line = Utilities::trim(line.substr(0, line.find('#')));
      if (line.compare(0, 11, "subsection ") == 0)
        current.push_back(Utilities::trim(line.substr(11)));
      else if (line == "end" && !current.empty())
        current.pop_back();
      else if (line.compare(0, 4, "set ") == 0 && current == path)
      {
        const std::string name
          = Utilities::trim(line.substr(4, line.find('=') - 4));
        if (name == entry)
          return number;
      }
    }
    return 0;
  }

  void
  ParameterFile::error(const std::vector<std::string> &path,
                       const std::string              &entry,
                       const std::string              &what) const
  {
    std::string where = file_name.empty() ? "(defaults)" : file_name;
    if (const unsigned int line = line_of(path, entry); line > 0)
      where += ":" + std::to_string(line);
    std::string full_name;
    for (const auto &s : path)
      full_name += s + "/";
    throw InputError(where + ": parameter '" + full_name + entry
                     + "': " + what);
  }

  Tensor<1, 3>
  ParameterFile::get_vector(const ParameterHandler &prm,
                            const std::string      &entry)
  {
    const auto   parts = Utilities::split_string_list(prm.get(entry), ',');
    Tensor<1, 3> v;
    for (unsigned int d = 0; d < 3; ++d)
      v[d] = Utilities::string_to_double(parts[d]);
    return v;
  }
} // namespace hyfrac
