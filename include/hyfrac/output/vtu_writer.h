#ifndef hyfrac_output_vtu_writer_h
#define hyfrac_output_vtu_writer_h

#include <array>
#include <string>
#include <vector>

namespace hyfrac
{
  /// One named array of a VTU file: point or cell data, 1, 3 or 6
  /// components (6: a symmetric tensor in VTK's order xx yy zz xy yz xz).
  struct VtuField
  {
    std::string         name;
    unsigned int        components;
    std::vector<double> values;
  };

  /**
   * Writes an unstructured grid of linear tetrahedra as a VTK XML file with
   * raw appended binary data (compact, fast, read by ParaView and VTK):
   * shared points (not one copy per cell), true cell data.
   */
  std::string
  vtu_contents(const std::vector<double>                      &points,
               const std::vector<std::array<unsigned int, 4>> &cells,
               const std::vector<VtuField>                    &point_data,
               const std::vector<VtuField>                    &cell_data);

  /// Points only (one VTK_VERTEX cell each), as for particles.
  /// A triangulated surface (VTK_TRIANGLE cells) in the same format.
  std::string
  vtu_triangle_contents(
    const std::vector<double>                      &points,
    const std::vector<std::array<unsigned int, 3>> &triangles,
    const std::vector<VtuField>                    &point_data,
    const std::vector<VtuField>                    &cell_data);

  std::string
  vtu_point_contents(const std::vector<double>   &points,
                     const std::vector<VtuField> &point_data);

  /// The parallel record that ties the ranks' pieces of one frame together.
  std::string
  pvtu_contents(const std::vector<std::string> &piece_files,
                const std::vector<VtuField>    &point_data,
                const std::vector<VtuField>    &cell_data);
} // namespace hyfrac

#endif
