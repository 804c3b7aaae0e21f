#include <algorithm>
#include <hyfrac/particles/particle_cloud.h>

namespace hyfrac
{
  namespace
  {
    /// Calls @p f on every per-particle array with its number of components.
    template <typename Cloud, typename F>
    void
    for_each_array(Cloud &c, const F &f)
    {
      f(c.position, 3);
      f(c.velocity, 3);
      f(c.force, 3);
      f(c.interaction_force, 3);
      f(c.mass, 1);
      f(c.volume, 1);
      f(c.radius, 1);
      f(c.pressure, 1);
      f(c.birth_pressure, 1);
      f(c.release_rate, 1);
      f(c.bulk_modulus, 1);
      f(c.damage, 1);
      f(c.birth_time, 1);
      f(c.id, 1);
      f(c.body, 1);
      f(c.reference_position, 3);
      f(c.birth_position, 3);
      f(c.birth_frame, 9);
      f(c.interaction_work, 1);
      f(c.friction_work, 1);
      f(c.surface_key, 1);
      f(c.surface_offset, 1);
      f(c.surface_gap, 1);
    }
  } // namespace

  void
  ParticleCloud::add(const std::vector<Birth> &births)
  {
    ++revision;
    const std::size_t n = size() + births.size();
    for_each_array(*this,
                   [n](auto &a, const unsigned int k)
                   {
                     // Geometric growth: one birth at a time stays linear.
                     if (k * n > a.capacity())
                       a.reserve(
                         std::max<std::size_t>(k * n, 2 * a.capacity()));
                   });
    for (const Birth &b : births)
    {
      for (unsigned int d = 0; d < 3; ++d)
      {
        position.push_back(b.position[d]);
        velocity.push_back(b.velocity[d]);
        force.push_back(0);
        interaction_force.push_back(0);
        reference_position.push_back(b.reference_position[d]);
        birth_position.push_back(b.position[d]);
      }
      for (const double m : b.frame)
        birth_frame.push_back(m);
      mass.push_back(b.mass);
      volume.push_back(b.volume);
      radius.push_back(b.radius);
      pressure.push_back(b.pressure);
      birth_pressure.push_back(b.pressure);
      release_rate.push_back(0);
      bulk_modulus.push_back(0);
      damage.push_back(b.damage);
      birth_time.push_back(b.time);
      id.push_back(b.id);
      body.push_back(b.body);
      interaction_work.push_back(0);
      friction_work.push_back(0);
      surface_key.push_back(no_surface);
      surface_offset.push_back(0);
      surface_gap.push_back(0);
    }
  }

  void
  ParticleCloud::remove(const std::size_t i)
  {
    ++revision;
    const std::size_t last = size() - 1;
    for_each_array(*this,
                   [i, last](auto &a, const unsigned int k)
                   {
                     for (unsigned int d = 0; d < k; ++d)
                       a[k * i + d] = a[k * last + d];
                     a.resize(k * last);
                   });
  }
} // namespace hyfrac
