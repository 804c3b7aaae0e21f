#ifndef hyfrac_mesh_body_h
#define hyfrac_mesh_body_h

#include <array>
#include <cstdint>
#include <deal.II/base/point.h>
#include <deal.II/base/tensor.h>
#include <hyfrac/base/parameter_file.h>
#include <hyfrac/base/small_matrix.h>
#include <memory>
#include <string>
#include <vector>

namespace hyfrac
{
  class MaterialModel;

  /**
   * Everything the input file says about one body: where its mesh comes
   * from, where it is placed, how it moves at the start, what it is made of
   * and which of its nodes have prescribed velocities. Each body is a
   * subsection of "Bodies", named in "Bodies/Names".
   */
  struct BodyParameters
  {
    static void
    declare_parameters(dealii::ParameterHandler &prm);

    /// Reads the subsection @p prm is in, the one at @p path in @p file.
    void
    parse_parameters(dealii::ParameterHandler       &prm,
                     const ParameterFile            &file,
                     const std::vector<std::string> &path);

    std::string name;

    /// "box", "cylinder", "sphere", or a .msh / .geo file name (resolved).
    std::string mesh;
    /// Whether the mesh comes from a file (.msh or .geo).
    bool
    is_mesh_file() const
    {
      return mesh != "box" && mesh != "cylinder" && mesh != "sphere";
    }
    /// Reorder a mesh file's cells and nodes along a space-filling curve.
    bool                        order_for_locality = true;
    dealii::Point<3>            box_lower;
    dealii::Point<3>            box_upper;
    std::array<unsigned int, 3> box_subdivisions;
    double                      radius;
    double                      length;
    unsigned int                refinements;
    double                      mesh_scale;

    dealii::Tensor<1, 3> translation;
    dealii::Tensor<1, 3> rotation_axis;
    double               rotation_angle; ///< radians
    dealii::Tensor<1, 3> velocity;
    dealii::Tensor<1, 3> angular_velocity;
    /// Three expressions of the reference coordinates x, y, z; overrides
    /// the rigid motion above when not empty.
    std::string initial_velocity_function;
    Sym3        initial_stress;

    /// Prescribed velocities on the nodes of some boundaries.
    bool                prescribed_on_all_nodes = false;
    std::uint64_t       prescribed_boundary_ids = 0;
    std::array<bool, 3> prescribed_components   = {{false, false, false}};
    std::string         prescribed_velocity_function;
    /// Per component, the boundary ids on which it is held at zero.
    std::array<std::uint64_t, 3> fixed_boundary_ids = {{0, 0, 0}};

    std::shared_ptr<MaterialModel> material;

  private:
    /// Refuses a generated mesh (box, cylinder, sphere) too large for this
    /// machine's memory, naming the entry that sets its size.
    void
    check_generated_size(const ParameterFile            &file,
                         const std::vector<std::string> &path) const;
  };
} // namespace hyfrac

#endif
