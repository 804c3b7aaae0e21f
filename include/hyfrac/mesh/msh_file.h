#ifndef hyfrac_mesh_msh_file_h
#define hyfrac_mesh_msh_file_h

#include <string>

namespace hyfrac
{
  /**
   * The checks of a gmsh file that deal.II's GridIn does not make, before
   * it reads the file; each throws an InputError naming body and file:
   *  - the file is an ASCII .msh of format 2.x or 4.1 (not binary, not
   *    another kind of file), and holds no byte that is not text (nothing
   *    of it is echoed);
   *  - no count of nodes or elements exceeds what a file of its size can
   *    hold (a corrupt count would otherwise ask for an impossible amount
   *    of memory), and its tetrahedra fit into this machine's memory;
   *  - no tetrahedron is inverted, naming it (gmsh tag and index among the
   *    tetrahedra): GridIn silently re-orients inverted cells, which hides
   *    a broken mesh.
   * What this reader does not understand beyond that is left to GridIn,
   * which reports its own errors.
   */
  void
  check_msh_file(const std::string &file_name, const std::string &body_name);
} // namespace hyfrac

#endif
