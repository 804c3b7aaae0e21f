// The decomposed debris cloud (issue 4: particles MPI-ready, ghosts and
// migration), on 2 ranks:
//  - a particle's records carry every value exactly (a cloud rebuilt from
//    its records equals it bit for bit);
//  - a cloud of 2,048 particles (an fcc lattice, 8^3 cells, compressed so
//    that the pressure and repulsion act, random velocities) moved 400
//    steps by the debris module replicated (every rank the whole cloud) and
//    decomposed (slabs, ghosts, migration): every particle is on exactly
//    one rank at the end, particles changed rank, the positions agree with
//    the replicated run to 1e-6 of the spacing, and total momentum is kept
//    to 1e-13 of sum m|v|.
//  - births into the decomposed cloud (deep inside particles of either
//    rank: merges; beside one: a cut radius; two in one step close
//    together: the second joins or is cut by the first; far from all:
//    kept whole) give the same particles, bit for bit (ids, masses,
//    volumes, radii, velocities), the same merges and the same booked
//    energy (to 1e-12) as on one rank, and each rank adds some.
// Reference: the replicated run (one rank's arithmetic), and conservation
// of momentum by the symmetric pair force. The pair sums run in another
// order when decomposed: the round-off differences (1.7e-15 spacings after
// 25 steps) grow about 30-fold per 100 steps in this dense, chaotic cloud
// (measured: 2e-13 after 100 steps, 3e-10 after 400), while ghosts found
// half as far as needed give 1e-3 spacings after 100 steps and 0.35 after
// 400.

#include <deal.II/base/mpi.h>
#include <fstream>
#include <hyfrac/boundary/ground.h>
#include <hyfrac/particles/debris.h>
#include <iostream>
#include <map>
#include <random>

using namespace hyfrac;

namespace
{
  constexpr double spacing = 1e-3, K = 36.7e9, rho = 2650;

  std::vector<ParticleCloud::Birth>
  lattice()
  {
    const double a     = spacing * std::sqrt(2.0);
    const double sigma = 0.5 * spacing; // overlapping: the repulsion acts
    const double basis[4][3]
      = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
    std::mt19937                           random(7);
    std::uniform_real_distribution<double> jitter(-1, 1);
    std::vector<ParticleCloud::Birth>      births;
    const unsigned int                     cells = 8;
    for (unsigned int k = 0; k < cells; ++k)
      for (unsigned int j = 0; j < cells; ++j)
        for (unsigned int i = 0; i < cells; ++i)
          for (const auto &b : basis)
          {
            ParticleCloud::Birth p{};
            p.id                        = births.size();
            p.volume                    = 4.0 / 3 * M_PI * std::pow(sigma, 3);
            p.mass                      = rho * p.volume;
            p.radius                    = sigma;
            p.pressure                  = 1e6;
            p.time                      = 0;
            const unsigned int index[3] = {i, j, k};
            for (unsigned int d = 0; d < 3; ++d)
            {
              p.position[d]           = (index[d] + b[d]) * a;
              p.reference_position[d] = p.position[d];
              p.velocity[d]           = 5.0 * jitter(random);
            }
            births.push_back(p);
          }
    return births;
  }

  /// Runs the cloud for @p steps; the positions by id, gathered.
  std::map<std::uint64_t, std::array<double, 3>>
  run(const bool         decomposed,
      const unsigned int steps,
      unsigned int      &moved,
      double            &drift)
  {
    const MPI_Comm world = MPI_COMM_WORLD;
    Debris         debris;
    debris.set_domain(dealii::Point<3>(-1, -1, -1),
                      dealii::Point<3>(1, 1, 1),
                      {K},
                      {rho});
    const Ground ground;
    debris.add(lattice(), ground, dealii::Tensor<1, 3>());
    if (decomposed)
      debris.distribute(world);
    std::vector<std::uint64_t> first_ids = debris.cloud().id;
    const auto                 momentum  = [&](double &scale)
    {
      const ParticleCloud &c = debris.cloud();
      dealii::Tensor<1, 3> p;
      scale = 0;
      for (std::size_t i = 0; i < c.size(); ++i)
        for (unsigned int d = 0; d < 3; ++d)
        {
          p[d] += c.mass[i] * c.velocity[3 * i + d];
          scale += c.mass[i] * std::abs(c.velocity[3 * i + d]);
        }
      // Replicated, every rank holds all: one rank's sums.
      if (!decomposed)
        return p;
      scale = dealii::Utilities::MPI::sum(scale, world);
      return dealii::Utilities::MPI::sum(p, world);
    };
    double                     scale = 0;
    const dealii::Tensor<1, 3> start = momentum(scale);
    double                     time = 0, dt_old = 0;
    for (unsigned int step = 0; step < steps; ++step)
    {
      const double dt
        = 0.5 * std::min(debris.compute_interaction_forces(time), 1e-6);
      if (step == 0)
        dt_old = dt;
      debris.add_body_forces(dealii::Tensor<1, 3>());
      debris.add_ground_forces(ground, 0.5 * (dt + dt_old));
      debris.integrate(0.5 * (dt + dt_old), dt);
      dt_old = dt;
      time += dt;
    }
    drift                  = (momentum(scale) - start).norm() / scale;
    const ParticleCloud &c = debris.cloud();
    // Particles held now that this rank did not hold after the first cut.
    std::sort(first_ids.begin(), first_ids.end());
    moved = 0;
    for (const std::uint64_t id : c.id)
      moved += !std::binary_search(first_ids.begin(), first_ids.end(), id);
    moved = dealii::Utilities::MPI::sum(moved, world);
    std::vector<double> mine;
    for (std::size_t i = 0; i < c.size(); ++i)
    {
      mine.push_back(static_cast<double>(c.id[i]));
      for (unsigned int d = 0; d < 3; ++d)
        mine.push_back(c.position[3 * i + d]);
    }
    std::map<std::uint64_t, std::array<double, 3>> all;
    for (const auto &part : dealii::Utilities::MPI::all_gather(world, mine))
      for (std::size_t k = 0; k < part.size(); k += 4)
      {
        const auto id = static_cast<std::uint64_t>(part[k]);
        if (decomposed && all.count(id))
          all[id][0] = std::numeric_limits<double>::quiet_NaN(); // twice
        else
          all[id] = {part[k + 1], part[k + 2], part[k + 3]};
      }
    return all;
  }
} // namespace

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const bool                               root
    = dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;
  std::ofstream out;
  if (root)
    out.open("output");

  // Records: a cloud rebuilt from its records is the same cloud.
  {
    Debris debris;
    debris.set_domain(dealii::Point<3>(-1, -1, -1),
                      dealii::Point<3>(1, 1, 1),
                      {K},
                      {rho});
    debris.add(lattice(), Ground(), dealii::Tensor<1, 3>());
    ParticleCloud            &c = debris.cloud();
    std::vector<unsigned int> all(c.size());
    for (unsigned int i = 0; i < c.size(); ++i)
      all[i] = i;
    c.surface_key[5] = 123456789012345ULL; // a 64-bit integer, bit for bit
    ParticleCloud copy;
    copy.append_records(c.records(all));
    const bool same = copy.position == c.position && copy.id == c.id
                      && copy.body == c.body && copy.mass == c.mass
                      && copy.surface_key == c.surface_key
                      && copy.birth_frame == c.birth_frame
                      && copy.bulk_modulus == c.bulk_modulus;
    if (root)
      out << "records carry every value: " << (same ? "yes" : "no") << "\n";
  }

  // Births: decomposed against one rank's arithmetic.
  {
    const MPI_Comm       world = MPI_COMM_WORLD;
    const auto           base  = lattice();
    const double         sigma = base[0].radius;
    dealii::Tensor<1, 3> gravity;
    gravity[2] = -9.81;
    std::mt19937                           random(11);
    std::uniform_real_distribution<double> jitter(-1, 1);
    std::vector<ParticleCloud::Birth>      births;
    const auto                             born =
      [&](const ParticleCloud::Birth &from, const std::array<double, 3> &offset)
    {
      ParticleCloud::Birth b = from;
      b.id                   = 100000 + births.size();
      for (unsigned int d = 0; d < 3; ++d)
      {
        b.position[d] += offset[d];
        b.reference_position[d] = b.position[d] - 0.3 * sigma * (d + 1);
        b.velocity[d]           = 3.0 * jitter(random);
      }
      births.push_back(b);
    };
    // Deep inside particles all over the cloud (both ranks' slabs).
    for (std::size_t k = 0; k < base.size(); k += 97)
      born(base[k], {{0.05 * sigma, -0.03 * sigma, 0.02 * sigma}});
    // Below the lattice (z < 0): beside its bottom layer (a cut radius),
    // far from it (whole), and pairs in one step: 0.1 and 1.5 radii apart.
    for (std::size_t k = 0; k < 64; k += 9)
    {
      born(base[k], {{0, 0, -1.6 * sigma}});
      born(base[k], {{0, 0, -8 * sigma}});
      born(base[k], {{0, 0, -12 * sigma}});
      born(base[k], {{0.1 * sigma, 0, -12 * sigma}});
      born(base[k], {{0, 0, -16 * sigma}});
      born(base[k], {{1.5 * sigma, 0, -16 * sigma}});
    }
    Debris one, split;
    for (Debris *d : {&one, &split})
    {
      d->set_domain(dealii::Point<3>(-1, -1, -1),
                    dealii::Point<3>(1, 1, 1),
                    {K},
                    {rho});
      d->add(base, Ground(), gravity);
    }
    split.distribute(world);
    const std::size_t before = split.cloud().size();
    one.add(births, Ground(), gravity);
    split.add(births, Ground(), gravity);
    const bool added_here = split.cloud().size() > before;

    const ParticleCloud                 &a = one.all_particles();
    const ParticleCloud                 &b = split.all_particles();
    std::map<std::uint64_t, std::size_t> at;
    for (std::size_t i = 0; i < a.size(); ++i)
      at[a.id[i]] = i;
    bool same = a.size() == b.size() && a.merged_id == b.merged_id
                && a.merged_into == b.merged_into
                && one.n_merged == split.n_merged;
    for (std::size_t j = 0; j < b.size() && same; ++j)
    {
      const auto found = at.find(b.id[j]);
      if (found == at.end())
      {
        same = false;
        break;
      }
      const std::size_t i = found->second;
      same                = a.mass[i] == b.mass[j] && a.volume[i] == b.volume[j]
             && a.radius[i] == b.radius[j];
      for (unsigned int d = 0; d < 3; ++d)
        same = same && a.velocity[3 * i + d] == b.velocity[3 * j + d]
               && a.position[3 * i + d] == b.position[3 * j + d];
    }
    std::size_t cut = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
      cut += a.id[i] >= 100000 && a.radius[i] < sigma;
    const double loss_one
      = one.report(gravity, Ground(), Leapfrog{0, 0}).birth_contact_loss;
    const double loss_split
      = split.report(gravity, Ground(), Leapfrog{0, 0}).birth_contact_loss;
    const bool every_rank
      = dealii::Utilities::MPI::min(added_here ? 1 : 0, world) == 1;
    if (root)
    {
      std::cout << "births " << births.size() << ": merged " << one.n_merged
                << ", cut " << cut << ", booked " << loss_one << " J / "
                << loss_split << " J" << std::endl;
      out << "births decomposed as on one rank (particles bit for bit, "
             "merges): "
          << (same && one.n_merged > 0 && cut > 0 ? "yes" : "no") << "\n"
          << "the same energy booked to 1e-12: "
          << (loss_one != 0
                  && std::abs(loss_split - loss_one)
                       <= 1e-12 * std::abs(loss_one)
                ? "yes"
                : "no")
          << "\n"
          << "births added on every rank: " << (every_rank ? "yes" : "no")
          << "\n";
    }
  }

  unsigned int           moved_replicated = 0, moved = 0;
  double                 drift_replicated = 0, drift = 0;
  constexpr unsigned int steps = 400;
  const auto reference  = run(false, steps, moved_replicated, drift_replicated);
  const auto decomposed = run(true, steps, moved, drift);
  double     largest    = 0;
  bool       complete   = reference.size() == decomposed.size();
  for (const auto &[id, x] : reference)
  {
    const auto found = decomposed.find(id);
    if (found == decomposed.end())
    {
      complete = false;
      continue;
    }
    for (unsigned int d = 0; d < 3; ++d)
      largest = std::max(largest, std::abs(found->second[d] - x[d]));
  }
  if (root)
  {
    std::cout << "particles " << reference.size() << " / " << decomposed.size()
              << ", changed rank " << moved << ", largest difference "
              << largest / spacing << " spacings, momentum drift " << drift
              << " (replicated " << drift_replicated << ")" << std::endl;
    out << "every particle on exactly one rank: "
        << (complete && !std::isnan(largest) ? "yes" : "no") << "\n"
        << "particles changed rank: " << (moved > 0 ? "yes" : "no") << "\n"
        << "positions as replicated to 1e-6 of the spacing: "
        << (largest < 1e-6 * spacing ? "yes" : "no") << "\n"
        << "momentum kept to 1e-13 of sum m|v|: "
        << (drift < 1e-13 ? "yes" : "no") << "\n";
  }
}
