#ifndef hyfrac_material_element_arrays_h
#define hyfrac_material_element_arrays_h

#include <array>
#include <deal.II/base/types.h>
#include <hyfrac/base/small_matrix.h>
#include <hyfrac/material/material_state.h>

namespace hyfrac
{
  /// The first element a kernel found inverted or not finite.
  struct ElementFailure
  {
    unsigned int element = dealii::numbers::invalid_unsigned_int;
    double       volume  = 0;
  };

  /**
   * What a material's element update reads and writes, as raw pointers into
   * the solid's flat arrays (indexed by local element, or 3 per local node
   * for positions and velocities): the kernels must not re-read the owning
   * containers' members in their loops, and the material layer needs no
   * knowledge of the solid that holds them.
   */
  struct ElementArrays
  {
    const double                      *position; ///< current, m
    const double                      *velocity; ///< mid-step, m/s
    const std::array<unsigned int, 4> *connectivity;
    const double                      *inverse_reference_volume; ///< 1/m^3
    /// J_a per local node; null unless a material uses the averaged nodal
    /// pressure.
    const double   *nodal_volume_ratio;
    Sym3           *stress;        ///< as the material stores it, Pa
    double         *volume;        ///< current, m^3
    double         *stress_work;   ///< J
    double         *element_force; ///< 12 per element, N
    MaterialState  *state;
    ElementFailure *failure; ///< set by an update that finds one
  };
} // namespace hyfrac

#endif
