#ifndef hyfrac_contact_surface_contact_h
#define hyfrac_contact_surface_contact_h

#include <hyfrac/base/parameter_file.h>
#include <vector>

namespace hyfrac
{
  class BoundarySurface;
  class SolidModel;
  struct ParticleCloud;

  /**
   * Debris particles as slave nodes against the master segments of the
   * intact mesh (Section 3.1 of the paper): penalty in the normal direction,
   * Coulomb friction (equation 4) in the tangential one, a viscous normal
   * damping for a chosen restitution, and every force applied to both
   * sides: to the particle, and (opposite) to the segment's three nodes by
   * the barycentric weights of the contact point.
   *
   * A particle is in contact with a segment when its centre (the slave
   * node: its radius plays no part here) lies behind the segment's plane,
   * by less than the segment's size, and projects inside the triangle; of
   * several, the one it is least deep behind. Stiffness k = kappa mu /
   * dt0^2 with mu the reduced mass of the particle and the contact point,
   * whose mass is 1 / sum_a (w_a^2 / m_a) (the ground's penalty, for two
   * moving sides).
   *
   * Search: the segments whose centres lie in the particles' bounding box
   * (grown by the largest segment) go into a uniform grid each step; each
   * particle looks at the 27 cells around it. The particles' forces are
   * computed in parallel and the reactions summed in particle order, so
   * the result does not depend on the number of threads; each rank handles
   * its own segments and the particles' forces are summed over ranks.
   */
  class SurfaceContact
  {
  public:
    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm, const ParameterFile &file);

    /// Adds the contact forces of step n to the particles' and the nodes'
    /// forces (the other forces must be in); @p penalty_factor and
    /// @p first_step are the ground's.
    void
    add_forces(SolidModel            &solid,
               const BoundarySurface &surface,
               ParticleCloud         &cloud,
               const double           penalty_factor,
               const double           first_step,
               const double           dt_average);

    /// Energy now in the springs, and the work of friction and damping so
    /// far, J (summed over ranks); deepest penetration now, m.
    double spring_energy   = 0;
    double dissipated      = 0;
    double max_penetration = 0;

  private:
    double friction    = 0.5;
    double restitution = 0.5;

    struct Contact
    {
      unsigned int particle;
      unsigned int segment;
      double       weights[3];
      double       force[3]; ///< on the particle
      double       energy;   ///< in the spring
      double       work;     ///< of friction and damping this step
      double       gap;
    };
    std::vector<Contact>      contacts;
    std::vector<unsigned int> cell_start, cell_entries;
  };
} // namespace hyfrac

#endif
