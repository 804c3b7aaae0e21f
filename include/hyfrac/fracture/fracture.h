#ifndef hyfrac_fracture_fracture_h
#define hyfrac_fracture_fracture_h

#include <array>
#include <cstdint>
#include <hyfrac/base/parameter_file.h>
#include <hyfrac/contact/boundary_surface.h>
#include <hyfrac/particles/particle_cloud.h>
#include <limits>
#include <vector>

namespace hyfrac
{
  class CheckpointWriter;
  class CheckpointReader;
  class SolidModel;
  class Statistics;

  /**
   * Failed elements out of the mesh, nodes into debris particles (Section
   * 3.2 of the paper).
   *
   * After every step it collects the elements that failed in it, on every
   * rank (each rank then knows every failure: a few numbers per element),
   * updates the boundary surface, and turns mesh into particles by one of
   * two rules:
   *
   * - node (the paper's): a node becomes a particle when every element
   *   around it has failed. The particle takes the node's lumped mass (a
   *   quarter of each element around it), position and velocity; its volume
   *   is a quarter of each element's volume when it failed, its pressure
   *   and damage the volume-weighted means of theirs when they failed. Its
   *   radius is that of the sphere of its volume, but at most half the
   *   shortest edge of those elements when they failed: neighbours are born
   *   apart (at most touching), so the soft-sphere repulsion does not push
   *   a cloud apart at birth; the pressure potential does, as intended.
   * - element (Johnson et al.'s): every failed element becomes a particle
   *   at its centre with its mass rho0 V0, taken from its four nodes (a
   *   quarter each), with the mean velocity of its nodes; a node left
   *   without mass leaves the mesh. Its radius is at most the element's
   *   inradius (adjacent centres are about two inradii apart).
   *
   * Either way mass and linear momentum move from the mesh to the particles
   * exactly (up to the rounding of one sum); the element rule loses the
   * kinetic energy of the nodes' velocity differences, which is accounted
   * as conversion loss.
   */
  class Fracture
  {
  public:
    enum class Rule
    {
      node,
      element
    };

    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm, const ParameterFile &file);

    /// @p surface, built, is the one the failures open; it must outlive
    /// this.
    void
    initialize(SolidModel &solid, BoundarySurface &surface);

    /// Collects the elements that failed in the last step, on all ranks;
    /// returns whether there are any.
    bool
    collect_failures(const SolidModel &solid);

    /// Takes the collected elements out of the mesh and returns the
    /// particles born of it (the same on every rank, sorted by id). Nodes
    /// turned into particles get mass and velocity 0.
    std::vector<ParticleCloud::Birth>
    convert(SolidModel &solid, const double time);

    Rule
    rule() const
    {
      return conversion_rule;
    }

    /// The global indices of the elements of the last collect_failures(),
    /// sorted (the same on every rank).
    std::vector<unsigned int>
    failed_cells() const;

    /// The columns of the breakage in a statistics row: the failed elements
    /// and the census of the fragments (pieces of intact mesh, how many hold
    /// 1 % of @p initial_mass, the largest's fraction of it) and, with
    /// debris (@p every_particle, every rank's particles), the particles
    /// left inside intact material.
    void
    add_statistics(Statistics          &stats,
                   const SolidModel    &solid,
                   const ParticleCloud *every_particle,
                   const double         initial_mass) const;

    /// Sums over the run: kinetic energy lost in conversions (J).
    double
    conversion_loss() const
    {
      return kinetic_loss;
    }

    /// The state a restart needs: written into a checkpoint, read back.
    void
    save(CheckpointWriter &out) const;
    void
    load(CheckpointReader &in);

  private:
    /// What every rank learns about an element that failed.
    struct Record
    {
      std::uint32_t cell;
      std::uint32_t body;
      double        mass;          ///< rho0 V0, kg
      double        volume;        ///< at failure, m^3
      double        pressure;      ///< at failure, Pa
      double        damage;        ///< at failure
      double        shortest_edge; ///< at failure, m
      double        inradius;      ///< at failure, m
      /// The deformation gradient at failure, row-major: after failure
      /// the element's nodes move freely and its shape means nothing.
      std::array<double, 9> deformation;
    };

    std::vector<Record> records; ///< of the last collect_failures()

    Rule             conversion_rule = Rule::node;
    BoundarySurface *boundary        = nullptr;
    /// Failure flags as last seen, per local element.
    std::vector<std::uint8_t> known_failed;
    /// Intact elements around each local node, on all ranks.
    std::vector<unsigned int> intact_elements_at_node;
    /// Per local node, over its failed elements (node rule).
    struct FailedSums
    {
      double                v0            = 0; ///< sum of V0
      double                pressure      = 0; ///< sum of V0 p
      double                damage        = 0; ///< sum of V0 phi
      double                volume        = 0; ///< sum of V / 4
      double                shortest_edge = std::numeric_limits<double>::max();
      std::array<double, 9> deformation{}; ///< sum of V0 F
    };
    std::vector<FailedSums> failed_sums;
    double                  kinetic_loss = 0;
  };
} // namespace hyfrac

#endif
