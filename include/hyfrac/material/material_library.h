#ifndef hyfrac_material_material_library_h
#define hyfrac_material_material_library_h

#include <hyfrac/base/parameter_file.h>
#include <string>
#include <vector>

namespace hyfrac
{
  /// The names of the library's materials, '|'-separated (for the pattern).
  std::string
  library_material_names();

  /**
   * Sets, in the "Material" subsection @p prm is in, every entry of the
   * library material @p name that the file @p file does not set itself (at
   * @p path). Sources of the values: doc/materials.md.
   */
  void
  apply_library_material(const std::string              &name,
                         dealii::ParameterHandler       &prm,
                         const ParameterFile            &file,
                         const std::vector<std::string> &path);
} // namespace hyfrac

#endif
