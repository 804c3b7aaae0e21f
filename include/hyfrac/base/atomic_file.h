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

  /**
   * Appends @p contents to the existing file @p file_name in one write: a
   * failed or short write is cut back to the old end, so the file never
   * ends in half a record. For files that grow by a record at a time (the
   * statistics rows) where rewriting the whole file would cost in
   * proportion to its length.
   */
  void
  append_to_file(const std::string &file_name, const std::string &contents);
} // namespace hyfrac

#endif
