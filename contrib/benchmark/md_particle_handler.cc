// The alternative the debris issue names: the same debris cloud as
// md-benchmark (202,612 particles on an fcc lattice of 1 mm spacing, 2 m/s
// thermal motion) held in deal.II's Particles::ParticleHandler on a
// hexahedral parallel::distributed::Triangulation covering it, stepped the
// way a ParticleHandler code does it (Lethe's DEM is the model): a Verlet
// list of pairs with a skin, built from the background cells and their 26
// neighbours after sort_particles_into_subdomains_and_cells(), rebuilt when
// a particle moved half the skin; the pair forces over the list (each pair
// once, both particles' forces); the leapfrog on the particles' properties.
// The pair force is a cut r^-12 repulsion (one division, one square root
// and a few products per pair), no dearer than hyfrac's soft-sphere and
// pressure pair, so the comparison favours the ParticleHandler.
//
// Prints "particle-handler: <N> particle-steps/s per core" (one thread, one
// rank), the list builds and the momentum drift. doc/performance.md has the
// comparison with md-benchmark run the same minutes.
//
// Usage: md-particle-handler [steps (default 300)] [lattice cells per edge
// (default 37)]

#include <deal.II/base/timer.h>
#include <deal.II/base/utilities.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/fe/mapping_q1.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/particles/particle_handler.h>
#include <iomanip>
#include <iostream>
#include <random>
#include <vector>

using namespace dealii;

namespace
{
  // Properties of a particle: mass, velocity (3), force (3), position at
  // the last list build (3).
  constexpr unsigned int mass = 0, velocity = 1, force = 4, listed_at = 7,
                         n_properties = 10;

  using Iterator = Particles::ParticleIterator<3>;
} // namespace

int
main(int argc, char **argv)
{
  Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const unsigned int               steps = argc > 1 ? std::stoi(argv[1]) : 300;
  const unsigned int               cells = argc > 2 ? std::stoi(argv[2]) : 37;

  const double spacing = 1e-3, a = spacing * std::sqrt(2.0);
  const double sigma = 0.9 * spacing, epsilon = 1e-9; // J
  // The skin lists about as many neighbours as md-benchmark's lists do.
  const double cutoff = 1.2 * spacing, skin = 0.25 * spacing;
  const double reach = cutoff + skin;
  const double rho = 2650, particle_mass = rho * 4.0 / 3 * M_PI * std::pow(0.45 * spacing, 3);
  // The step md-benchmark takes.
  const double dt = 5e-7;

  // The background mesh: cells at least as wide as the lists' reach.
  const double        size = cells * a;
  const Point<3>      lower(-a, -a, -a), upper(size + a, size + a, size + a);
  const unsigned int  n_cells = std::floor((upper[0] - lower[0]) / reach);
  parallel::distributed::Triangulation<3> mesh(MPI_COMM_WORLD);
  GridGenerator::subdivided_hyper_rectangle(
    mesh, {n_cells, n_cells, n_cells}, lower, upper);
  const MappingQ1<3>             mapping;
  Particles::ParticleHandler<3>  particles(mesh, mapping, n_properties);

  // The neighbours of each cell (those sharing a vertex, itself included).
  std::vector<std::vector<typename Triangulation<3>::active_cell_iterator>>
    neighbours(mesh.n_active_cells());
  {
    const auto at_vertex = GridTools::vertex_to_cell_map(mesh);
    for (const auto &cell : mesh.active_cell_iterators())
    {
      std::set<typename Triangulation<3>::active_cell_iterator> around;
      for (const unsigned int v : cell->vertex_indices())
        around.insert(at_vertex[cell->vertex_index(v)].begin(),
                      at_vertex[cell->vertex_index(v)].end());
      neighbours[cell->active_cell_index()].assign(around.begin(),
                                                   around.end());
    }
  }

  // Off the cells' faces: deal.II 9.4's first sort lost 1.3 % of the
  // particles of a lattice lying exactly on faces (signal particle_lost).
  const double          shift = 0.1234 * spacing;
  Timer                 setup;
  std::vector<Point<3>> positions;
  const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  for (unsigned int k = 0; k < cells; ++k)
    for (unsigned int j = 0; j < cells; ++j)
      for (unsigned int i = 0; i < cells; ++i)
        for (const auto &b : basis)
          positions.emplace_back((i + b[0]) * a + shift,
                                 (j + b[1]) * a + shift,
                                 (k + b[2]) * a + shift);
  particles.insert_particles(positions);
  unsigned int n_lost = 0;
  particles.signals.particle_lost.connect(
    [&](const auto &p, const auto &cell) {
      if (n_lost++ < 3)
        std::cout << "lost: particle at " << p->get_location() << " from the cell at " << cell->center() << std::endl;
    });
  std::mt19937                           random(12345);
  std::uniform_real_distribution<double> jitter(-1, 1);
  for (auto &p : particles)
  {
    const ArrayView<double> q = p.get_properties();
    q[mass]                   = particle_mass;
    for (unsigned int d = 0; d < 3; ++d)
      q[velocity + d] = 2.0 * jitter(random);
  }
  std::cout << "setup " << setup.wall_time() << " s, " << particles.n_global_particles()
            << " particles on " << mesh.n_active_cells() << " cells" << std::endl;

  const auto momentum = [&]()
  {
    Tensor<1, 3> m;
    for (const auto &p : particles)
      for (unsigned int d = 0; d < 3; ++d)
        m[d] += p.get_properties()[mass] * p.get_properties()[velocity + d];
    return m;
  };
  const Tensor<1, 3> start = momentum();

  std::vector<std::pair<Iterator, Iterator>> pairs;
  unsigned int                               n_builds = 0;
  double                                     build_time = 0, pair_time = 0;
  const auto                                 build = [&]()
  {
    Timer clock;
    ++n_builds;
    particles.sort_particles_into_subdomains_and_cells();
    pairs.clear();
    for (const auto &cell : mesh.active_cell_iterators())
    {
      if (particles.n_particles_in_cell(cell) == 0)
        continue;
      const auto mine = particles.particles_in_cell(cell);
      for (const auto &other : neighbours[cell->active_cell_index()])
      {
        const auto theirs = particles.particles_in_cell(other);
        for (auto p = mine.begin(); p != mine.end(); ++p)
          for (auto q = theirs.begin(); q != theirs.end(); ++q)
            if (p->get_id() < q->get_id()
                && p->get_location().distance_square(q->get_location())
                     < reach * reach)
              pairs.emplace_back(p, q);
      }
    }
    for (auto &p : particles)
    {
      const Point<3>          x = p.get_location();
      const ArrayView<double> q = p.get_properties();
      for (unsigned int d = 0; d < 3; ++d)
        q[listed_at + d] = x[d];
    }
    build_time += clock.wall_time();
  };

  build();
  build_time = 0;
  Timer timer;
  for (unsigned int step = 0; step < steps; ++step)
  {
    Timer clock;
    for (auto &p : particles)
      for (unsigned int d = 0; d < 3; ++d)
        p.get_properties()[force + d] = 0;
    for (auto &[p, q] : pairs)
    {
      const Tensor<1, 3> r  = p->get_location() - q->get_location();
      const double       r2 = r.norm_square();
      if (r2 >= cutoff * cutoff)
        continue;
      const double s2 = sigma * sigma / r2, s6 = s2 * s2 * s2;
      const double f_over_r = 12 * epsilon * s6 * s6 / r2;
      const ArrayView<double> fp = p->get_properties(), fq = q->get_properties();
      for (unsigned int d = 0; d < 3; ++d)
      {
        fp[force + d] += f_over_r * r[d];
        fq[force + d] -= f_over_r * r[d];
      }
    }
    pair_time += clock.wall_time();
    bool moved_far = false;
    for (auto &p : particles)
    {
      const ArrayView<double> q = p.get_properties();
      Point<3>                x = p.get_location();
      double                  moved2 = 0;
      for (unsigned int d = 0; d < 3; ++d)
      {
        q[velocity + d] += dt * q[force + d] / q[mass];
        x[d] += dt * q[velocity + d];
        moved2 += std::pow(x[d] - q[listed_at + d], 2);
      }
      p.set_location(x);
      moved_far = moved_far || moved2 > 0.25 * skin * skin;
    }
    if (moved_far)
      build();
  }
  const double wall = timer.wall_time();
  double       scale = 0;
  for (const auto &p : particles)
    for (unsigned int d = 0; d < 3; ++d)
      scale += p.get_properties()[mass] * std::abs(p.get_properties()[velocity + d]);
  const double rate = double(particles.n_global_particles()) * steps / wall;
  std::cout << std::setprecision(3) << steps << " steps in " << wall << " s, "
            << n_builds << " list builds, "
            << 2.0 * pairs.size() / particles.n_global_particles()
            << " listed neighbours each, momentum drift "
            << (momentum() - start).norm() / scale << " of sum m|v|, "
            << n_lost << " particles lost; list builds " << build_time
            << " s, pair forces " << pair_time << " s, the rest (leapfrog) "
            << wall - build_time - pair_time << " s"
            << std::endl
            << "particle-handler: " << rate << " particle-steps/s per core"
            << std::endl;
}
