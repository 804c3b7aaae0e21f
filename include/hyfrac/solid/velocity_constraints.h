#ifndef hyfrac_solid_velocity_constraints_h
#define hyfrac_solid_velocity_constraints_h

#include <array>
#include <deal.II/base/function_parser.h>
#include <memory>
#include <vector>

namespace hyfrac
{
  class CheckpointWriter;
  class CheckpointReader;
  class SolidModel;
  struct BodyParameters;

  /**
   * Prescribed velocities on the nodes of chosen boundaries, and velocity
   * components held at zero (roller and symmetry planes, clamps), for
   * verification problems; a prescribed component wins over a fixed one.
   * After the
   * velocity update the prescribed components are overwritten; the force
   * that did it is the reaction, and its work goes to the external work.
   */
  class VelocityConstraints
  {
  public:
    void
    initialize(const SolidModel                  &solid,
               const std::vector<BodyParameters> &bodies);

    bool
    empty() const
    {
      return nodes.empty();
    }

    /// Sets the prescribed components of the owned nodes to their values at
    /// @p time, after the free velocity update, and adds up the reactions'
    /// work (with the velocities stored by store_old_velocities()).
    void
    apply(SolidModel &solid, const double time);

    /// Remembers the velocities before the update (for the reaction work).
    void
    store_old_velocities(const SolidModel &solid);

    /// Sum over all ranks of the reactions' work since the start, J.
    double
    work(const SolidModel &solid) const;

    /// The state a restart needs: written into a checkpoint, read back.
    void
    save(CheckpointWriter &out) const;
    void
    load(CheckpointReader &in);

  private:
    struct Node
    {
      unsigned int        node;
      unsigned int        body;
      std::array<bool, 3> prescribed; ///< set from the body's function
      std::array<bool, 3> fixed;      ///< held at zero
    };
    std::vector<Node>                                       nodes;
    std::vector<double>                                     old_velocity;
    std::vector<double>                                     reaction_work;
    std::vector<std::unique_ptr<dealii::FunctionParser<3>>> functions;
  };
} // namespace hyfrac

#endif
