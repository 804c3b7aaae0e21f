#ifndef hyfrac_contact_surface_contact_h
#define hyfrac_contact_surface_contact_h

#include <cstdint>
#include <functional>
#include <hyfrac/base/parameter_file.h>
#include <hyfrac/base/uninitialized_vector.h>
#include <hyfrac/contact/candidate_lists.h>
#include <hyfrac/contact/contact_forces.h>
#include <hyfrac/contact/contact_law.h>
#include <hyfrac/contact/contact_slaves.h>
#include <hyfrac/contact/narrow_phase.h>
#include <limits>
#include <memory>
#include <mpi.h>
#include <vector>

namespace hyfrac
{
  class CheckpointWriter;
  class CheckpointReader;
  class BoundarySurface;
  class SolidModel;
  struct ParticleCloud;
  class SegmentGrid;

  /**
   * Contact of slave points with the master segments of the intact mesh
   * (Section 3.1 and equation 4 of the paper), between bodies, within a
   * broken body, and of debris particles with the surfaces.
   *
   * Masters: the segments of the BoundarySurface. Slaves: the surface nodes
   * of every body (when more than one body is in the scene, or a body can
   * touch itself) and every debris particle (its centre). Every surface
   * node is a slave and every surface face a master (two passes, symmetric
   * between the bodies).
   *
   * A slave is in contact with a segment when it lies behind the segment's
   * plane, by less than the segment's size, and its projection on the
   * plane falls inside the triangle or beside it by at most a quarter of
   * the depth
   * (the gaps between the prisms of a bent surface); of several, the one
   * whose closest point is nearest. It is ignored if
   * it was already behind that plane at the previous step without being in
   * contact (it was there before the segment was: an initial overlap, a
   * particle born inside, a face that a failure just uncovered): the
   * penalty then counts only the penetration beyond that depth, which
   * follows the slave out. A slave that passes from one segment to another
   * keeps the penetration it had. Slave nodes never touch their own segments,
   * and a slave node and a segment must face each other (the node's normal, the
   * mean of its segments', against the segment's): neighbouring faces of a
   * body's own surface are never in contact.
   *
   * Law: normal spring k = kappa mu / dt_e^2, with mu the reduced mass of
   * the slave and the contact point (whose mass is 1 / sum_a w_a^2 / m_a
   * for the barycentric weights w_a) and dt_e the stable step of the
   * master's element (its smallest altitude over its wave speed): the
   * element's stiffness and size, and omega dt <= sqrt(kappa) whatever the
   * mesh, so that the explicit step stays stable. A dashpot for a chosen
   * restitution, Coulomb friction (the force that stops the relative
   * sliding in one step, capped at mu_f F_N), and every force applied to
   * both sides: to the slave, and (opposite) to the segment's nodes by the
   * weights.
   *
   * Search: candidate segments per slave within reach plus a skin, from a
   * uniform grid (bucket sort) of the segments; rebuilt when any slave has
   * moved half the skin, or the surface or the particles changed. The
   * narrow phase runs every step on the candidates. Both are linear in the
   * number of slaves and segments and run on all threads, as does each
   * contact's law; the forces and sums are added in slave order, so the
   * result does not depend on the number of threads. Under MPI every rank sees
   * every slave (the surface nodes and the particles of a distributed cloud are
   * gathered) and tests them against its own segments; the contacts found are
   * gathered and each slave keeps the same one on every rank (doc/contact.md:
   * what this costs).
   */
  class SurfaceContact
  {
  public:
    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm, const ParameterFile &file);

    /// Whether the bodies' surfaces can touch at all (more than one body,
    /// or self contact from the start): then the boundary surface must
    /// exist even if nothing can break.
    bool
    bodies_can_touch(const unsigned int n_bodies) const;

    /// Sets the elements' stable steps; @p n_bodies as in the scene.
    void
    initialize(const SolidModel &solid, const unsigned int n_bodies);

    /**
     * Adds the contact forces of step n to the forces of the slave nodes,
     * of the particles of @p cloud (may be null) and of the segments'
     * nodes. @p cloud_is_distributed: each rank holds its own particles
     * (Debris::distribute), not all of them. @p previous_step brought the
     * points where they are; @p dt_average is the velocity update's step.
     */
    void
    add_forces(SolidModel            &solid,
               const BoundarySurface &surface,
               ParticleCloud         *cloud,
               const bool             cloud_is_distributed,
               const double           previous_step,
               const double           dt_average);

    /// Charges the friction and damping forces of the last add_forces()
    /// with their work, after the nodes' velocity update of the step
    /// (ghosts included) and before the particles' (from their total
    /// force); @p dt as in add_forces().
    void
    charge_work(const SolidModel    &solid,
                const ParticleCloud *cloud,
                const double         dt)
    {
      forces.charge_work(solid, cloud, dt);
    }

    /// Summed over ranks: the energy now in the springs, the work of
    /// friction and damping so far (J), the deepest penetration now (m),
    /// the normal force now between bodies (slave nodes only, N).
    using Report = ContactForces::Report;
    Report
    report(const MPI_Comm communicator) const
    {
      return forces.report(communicator);
    }

    /// Whether the slave nodes take part (several bodies, or the surface
    /// of one has opened).
    bool
    nodes_are_slaves(const BoundarySurface &surface) const;

    /// Number of candidate-list builds so far, and of patches (the lists
    /// kept where the surface and the particles did not change).
    unsigned int
    n_searches() const
    {
      return lists.n_searches();
    }
    unsigned int
    n_patches() const
    {
      return lists.n_patches();
    }

    /// The state a restart needs: written into a checkpoint, read back.
    void
    save(CheckpointWriter &out) const;
    void
    load(CheckpointReader &in);

  private:
    using NodeSlave    = ContactSlaves::NodeSlave;
    using ContactState = ContactSlaves::ContactState;
    using SlaveView    = ContactSlaves::View;


    enum class SelfContact
    {
      automatic,
      always,
      never
    };



    /// Self contact is on (its mode, and whether the surface has opened).
    bool
    self_contact_on(const BoundarySurface &surface) const;

    ContactLaw   body_law, debris_law;
    double       penalty_factor = 0.1;
    double       skin_factor    = 0.25;
    SelfContact  self_contact   = SelfContact::automatic;
    unsigned int n_bodies       = 1;
    /// One pass (Contact/Passes): between two bodies only the first one's
    /// nodes are slaves; slave_side[P * n_bodies + Q] says whether body P's
    /// nodes are slaves of body Q's segments (both ways with two passes).
    bool                      one_pass = false;
    std::vector<std::uint8_t> slave_side;
    unsigned int              rank    = 0;
    unsigned int              n_ranks = 1;
    /// This step's slaves and their contact states.
    ContactSlaves contact_slaves;
    /// The narrow phase: the listed segments' frames and this step's hits.
    NarrowPhase narrow;
    using Hit       = NarrowPhase::Hit;
    using ChunkHits = NarrowPhase::ChunkHits;
    /// The broad phase: each slave's candidate segments.
    CandidateLists lists;
    /// Which slaves may touch which segments now.
    CandidateLists::Pairing
    pairing(const BoundarySurface &surface) const
    {
      return {self_contact_on(surface), one_pass, n_bodies, slave_side.data()};
    }
    /// Inverse of the stable step of each local element at the reference
    /// state, 1/s (the penalty's law multiplies by it).
    std::vector<double> element_rate;



    /// What the law of four pressed contacts gives (add_forces()), lane l
    /// one contact.
    struct alignas(32) LawBlock
    {
      double gap[4];      ///< the penalty's, < 0
      double force[3][4]; ///< on the slave
      double beyond_spring[3][4];
      double fn[4]; ///< normal force
      double k[4];  ///< spring
    };
    /// The forces booked and their work.
    ContactForces forces;
  };
} // namespace hyfrac

#endif
