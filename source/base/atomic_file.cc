#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <hyfrac/base/atomic_file.h>
#include <hyfrac/base/input_error.h>
#include <sys/stat.h>
#include <unistd.h>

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

  void
  append_to_file(const std::string &file_name, const std::string &contents)
  {
    const int fd = ::open(file_name.c_str(), O_WRONLY | O_APPEND);
    if (fd < 0)
      throw RunError("cannot append to '" + file_name
                     + "': " + std::strerror(errno));
    struct stat before;
    const bool  have_size = ::fstat(fd, &before) == 0;
    std::size_t written   = 0;
    int         error     = 0;
    while (written < contents.size())
    {
      const ssize_t n
        = ::write(fd, contents.data() + written, contents.size() - written);
      if (n < 0 && errno == EINTR)
        continue;
      if (n <= 0)
      {
        error = n < 0 ? errno : ENOSPC;
        break;
      }
      written += n;
    }
    if (error != 0 && have_size)
      (void)!::ftruncate(fd, before.st_size);
    ::close(fd);
    if (error != 0)
      throw RunError("cannot append to '" + file_name
                     + "': " + std::strerror(error));
  }
} // namespace hyfrac
