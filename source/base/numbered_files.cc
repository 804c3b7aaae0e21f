#include <algorithm>
#include <cctype>
#include <filesystem>
#include <hyfrac/base/numbered_files.h>

namespace hyfrac
{
  std::vector<std::pair<unsigned long, std::string>>
  numbered_files(const std::string &directory,
                 const std::string &prefix,
                 const std::string &suffix,
                 std::string       *error_message)
  {
    std::vector<std::pair<unsigned long, std::string>> found;
    std::error_code                                    error;
    for (const auto &entry :
         std::filesystem::directory_iterator(directory, error))
    {
      const std::string name = entry.path().filename().string();
      if (name.size() <= prefix.size() + suffix.size()
          || name.compare(0, prefix.size(), prefix) != 0
          || name.compare(name.size() - suffix.size(), suffix.size(), suffix)
               != 0)
        continue;
      const std::string number
        = name.substr(prefix.size(),
                      name.size() - prefix.size() - suffix.size());
      if (std::all_of(number.begin(),
                      number.end(),
                      [](const unsigned char c) { return std::isdigit(c); }))
        found.emplace_back(std::stoul(number), entry.path().string());
    }
    if (error && error_message != nullptr
        && error != std::errc::no_such_file_or_directory)
      *error_message = error.message();
    std::sort(found.begin(), found.end());
    return found;
  }
} // namespace hyfrac
