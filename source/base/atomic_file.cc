#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <hyfrac/base/atomic_file.h>
#include <hyfrac/base/input_error.h>

namespace hyfrac
{
  void
  write_file_atomically(const std::string &file_name,
                        const std::string &contents)
  {
    const std::string temporary = file_name + ".part";
    // The reason of a failed open or write: the stream sets errno.
    const auto cause = []
    { return errno != 0 ? std::string(": ") + std::strerror(errno) : ""; };
    errno = 0;
    {
      std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
      out.write(contents.data(), contents.size());
      out.flush();
      if (!out)
      {
        const std::string why = cause();
        std::remove(temporary.c_str());
        throw RunError("cannot write '" + temporary + "'" + why);
      }
    }
    if (std::rename(temporary.c_str(), file_name.c_str()) != 0)
    {
      const std::string why = cause();
      std::remove(temporary.c_str());
      throw RunError("cannot rename '" + temporary + "' to '" + file_name + "'"
                     + why);
    }
  }
} // namespace hyfrac
