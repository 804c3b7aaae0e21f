#include <cstdio>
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
    {
      std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
      out.write(contents.data(), contents.size());
      out.flush();
      if (!out)
        throw RunError("cannot write '" + temporary + "'");
    }
    if (std::rename(temporary.c_str(), file_name.c_str()) != 0)
      throw RunError("cannot rename '" + temporary + "' to '" + file_name
                     + "'");
  }
} // namespace hyfrac
