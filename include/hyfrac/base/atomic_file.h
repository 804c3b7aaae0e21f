#ifndef hyfrac_base_atomic_file_h
#define hyfrac_base_atomic_file_h

#include <string>

namespace hyfrac
{
  /**
   * Writes @p contents to @p file_name so that a crash at any moment leaves
   * either the old file or the new one, never a half-written one: the data
   * go to a temporary file in the same directory, which is flushed and then
   * renamed over the target (rename is atomic on POSIX file systems).
   */
  void
  write_file_atomically(const std::string &file_name,
                        const std::string &contents);
} // namespace hyfrac

#endif
