#ifndef hyfrac_base_numbered_files_h
#define hyfrac_base_numbered_files_h

#include <string>
#include <utility>
#include <vector>

namespace hyfrac
{
  /**
   * The entries of @p directory named @p prefix, a number, @p suffix
   * ("snapshot-00012.h5", "step-000000459"), as (number, path), in
   * increasing number. A directory that does not exist has none;
   * @p error_message, if given, is set when the directory cannot be read.
   */
  std::vector<std::pair<unsigned long, std::string>>
  numbered_files(const std::string &directory,
                 const std::string &prefix,
                 const std::string &suffix,
                 std::string       *error_message = nullptr);
} // namespace hyfrac

#endif
