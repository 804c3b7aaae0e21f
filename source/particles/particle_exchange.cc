#include <algorithm>
#include <deal.II/base/mpi.h>
#include <hyfrac/base/all_gather.h>
#include <hyfrac/particles/particle_cloud.h>
#include <hyfrac/particles/particle_exchange.h>
#include <limits>

namespace hyfrac
{
  ParticleExchange::ParticleExchange(const MPI_Comm communicator)
      : communicator(communicator)
      , rank(dealii::Utilities::MPI::this_mpi_process(communicator))
      , ranks(dealii::Utilities::MPI::n_mpi_processes(communicator))
      , cut(ranks + 1, 0.0)
      , send(ranks)
      , receive_counts(ranks, 0)
  {
    cut.front() = -std::numeric_limits<double>::infinity();
    cut.back()  = std::numeric_limits<double>::infinity();
  }

  unsigned int
  ParticleExchange::owner(const double *x) const
  {
    // The first cut above x, among the inner ones.
    return std::upper_bound(cut.begin() + 1, cut.end() - 1, x[axis])
           - (cut.begin() + 1);
  }

  void
  ParticleExchange::partition(ParticleCloud &cloud, const bool replicated)
  {
    const std::size_t n = cloud.size();
    const double     *x = cloud.position.data();
    // The longest axis of the cloud's box.
    double lower[3], upper[3];
    for (unsigned int d = 0; d < 3; ++d)
    {
      lower[d] = std::numeric_limits<double>::max();
      upper[d] = -lower[d];
      for (std::size_t i = 0; i < n; ++i)
      {
        lower[d] = std::min(lower[d], x[3 * i + d]);
        upper[d] = std::max(upper[d], x[3 * i + d]);
      }
    }
    if (!replicated)
    {
      dealii::Utilities::MPI::min(dealii::ArrayView<const double>(lower, 3),
                                  communicator,
                                  dealii::ArrayView<double>(lower, 3));
      dealii::Utilities::MPI::max(dealii::ArrayView<const double>(upper, 3),
                                  communicator,
                                  dealii::ArrayView<double>(upper, 3));
    }
    // The longest axis, kept from one partition to the next unless another
    // has grown a quarter longer: near-equal extents would otherwise swap
    // the axis back and forth and move most particles at every cut.
    unsigned int longest = 0;
    for (unsigned int d = 1; d < 3; ++d)
      if (upper[d] - lower[d] > upper[longest] - lower[longest])
        longest = d;
    if (!partitioned
        || upper[longest] - lower[longest] > 1.25 * (upper[axis] - lower[axis]))
      axis = longest;
    partitioned = true;

    // Equal counts from a sample of the coordinates (about a thousand per
    // rank), sorted: the same cuts on every rank.
    const std::size_t   every = std::max<std::size_t>(1, n / 1024);
    std::vector<double> sample;
    for (std::size_t i = 0; i < n; i += every)
      sample.push_back(x[3 * i + axis]);
    if (!replicated)
    {
      std::vector<std::vector<double>> all
        = dealii::Utilities::MPI::all_gather(communicator, sample);
      sample.clear();
      for (const auto &part : all)
        sample.insert(sample.end(), part.begin(), part.end());
    }
    std::sort(sample.begin(), sample.end());
    for (unsigned int r = 1; r < ranks; ++r)
      cut[r] = sample.empty() ? 0.0 : sample[r * sample.size() / ranks];

    std::vector<bool>                      mine(n);
    std::vector<std::vector<unsigned int>> leaving(ranks);
    for (std::size_t i = 0; i < n; ++i)
    {
      const unsigned int o = owner(x + 3 * i);
      mine[i]              = o == rank;
      if (!mine[i])
        leaving[o].push_back(i);
    }
    if (replicated)
    {
      cloud.keep_only(mine);
      return;
    }
    std::vector<std::vector<double>> parts(ranks);
    for (unsigned int r = 0; r < ranks; ++r)
      parts[r] = cloud.records(leaving[r]);
    std::vector<int>          counts;
    const std::vector<double> arriving
      = all_to_all_records(communicator, parts, counts);
    cloud.keep_only(mine);
    cloud.append_records(arriving);
  }

  void
  ParticleExchange::find_ghosts(const ParticleCloud &cloud,
                                const double         width,
                                const double         largest_radius,
                                GhostParticles      &ghosts)
  {
    const double                    *x = cloud.position.data();
    std::vector<std::vector<double>> parts(ranks);
    for (unsigned int r = 0; r < ranks; ++r)
    {
      send[r].clear();
      if (r == rank)
        continue;
      for (std::size_t i = 0; i < cloud.size(); ++i)
      {
        const double c = x[3 * i + axis];
        if (c >= cut[r] - width && c < cut[r + 1] + width)
        {
          send[r].push_back(i);
          parts[r].insert(parts[r].end(), x + 3 * i, x + 3 * i + 3);
          parts[r].push_back(cloud.radius[i]);
          parts[r].push_back(cloud.bulk_modulus[i]);
          parts[r].push_back(cloud.pressure[i]);
          parts[r].push_back(cloud.volume[i]);
        }
      }
    }
    const std::vector<double> in
      = all_to_all_records(communicator, parts, receive_counts);
    ghosts.largest_radius            = largest_radius;
    constexpr unsigned int per_ghost = 7;
    const std::size_t      n         = in.size() / per_ghost;
    ghosts.position.resize(3 * n);
    ghosts.radius.resize(n);
    ghosts.bulk_modulus.resize(n);
    ghosts.pressure.resize(n);
    ghosts.volume.resize(n);
    for (std::size_t g = 0; g < n; ++g)
    {
      const double *v = &in[per_ghost * g];
      std::copy_n(v, 3, &ghosts.position[3 * g]);
      ghosts.radius[g]       = v[3];
      ghosts.bulk_modulus[g] = v[4];
      ghosts.pressure[g]     = v[5];
      ghosts.volume[g]       = v[6];
    }
  }

  void
  ParticleExchange::update_ghosts(const ParticleCloud &cloud,
                                  GhostParticles      &ghosts) const
  {
    std::vector<std::vector<double>> parts(ranks);
    for (unsigned int r = 0; r < ranks; ++r)
      for (const unsigned int i : send[r])
      {
        parts[r].insert(parts[r].end(),
                        cloud.position.begin() + 3 * i,
                        cloud.position.begin() + 3 * i + 3);
        parts[r].push_back(cloud.pressure[i]);
      }
    std::vector<int>          counts;
    const std::vector<double> in
      = all_to_all_records(communicator, parts, counts);
    for (std::size_t g = 0; g < ghosts.size(); ++g)
    {
      std::copy_n(&in[4 * g], 3, &ghosts.position[3 * g]);
      ghosts.pressure[g] = in[4 * g + 3];
    }
  }
} // namespace hyfrac
