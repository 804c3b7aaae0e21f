#include <deal.II/base/mpi.h>
#include <deal.II/base/parallel.h>
#include <hyfrac/base/all_gather.h>
#include <hyfrac/base/checkpoint_archive.h>
#include <hyfrac/contact/contact_slaves.h>
#include <hyfrac/particles/particle_cloud.h>
#include <hyfrac/solid/solid_model.h>

namespace hyfrac
{
  using namespace dealii;

  void
  ContactSlaves::initialize(const SolidModel &solid)
  {
    rank    = Utilities::MPI::this_mpi_process(solid.communicator);
    n_ranks = Utilities::MPI::n_mpi_processes(solid.communicator);
    static_assert(ContactState{}.key == ParticleCloud::no_surface,
                  "a node without contact has no segment");
    node_state.assign(solid.n_owned_nodes(), ContactState{});
    steps = 0;
  }

  void
  ContactSlaves::clear_nodes()
  {
    node_records.clear();
    refresh_valid = false;
  }

  ContactSlaves::View
  ContactSlaves::view(const ParticleCloud *cloud) const
  {
    View view;
    view.records         = node_records.data();
    view.n_nodes         = node_records.size();
    view.n_particles     = cloud ? cloud->size() : 0;
    view.in_place        = in_place;
    view.recorded        = recorded_surface.data();
    view.node_x          = step_position;
    view.node_v          = step_velocity;
    view.node_m          = step_mass;
    view.states          = node_state.data();
    view.step            = steps;
    view.rank            = rank;
    view.particle_x      = cloud ? cloud->position.data() : nullptr;
    view.particle_v      = cloud ? cloud->velocity.data() : nullptr;
    view.particle_m      = cloud ? cloud->mass.data() : nullptr;
    view.particle_key    = cloud ? cloud->surface_key.data() : nullptr;
    view.particle_offset = cloud ? cloud->surface_offset.data() : nullptr;
    view.particle_gap    = cloud ? cloud->surface_gap.data() : nullptr;
    return view;
  }

  void
  ContactSlaves::gather_nodes(const SolidModel &solid, const bool full)
  {
    const std::size_t         n_own        = solid.surface_nodes.size();
    const MPI_Comm            communicator = solid.communicator;
    std::vector<unsigned int> counts;
    bool                      sparse = false;
    if (n_ranks > 1)
    {
      counts = all_gather_records(communicator,
                                  std::vector<unsigned int>{
                                    static_cast<unsigned int>(n_own)});
      sparse = !full && refresh_valid && counts == gathered_counts;
    }
    // The records are filled in place (on one rank, or between builds in
    // this rank's block), else in a kept buffer for the all-gather: no
    // buffer of the size of the surface is made and freed at every step.
    NodeSlave *out;
    if (n_ranks == 1)
    {
      in_place      = true;
      step_position = solid.position.begin();
      step_velocity = solid.velocity.begin();
      step_mass     = solid.mass.begin();
      nodes_current = true;
      if (node_records.size() == n_own
          && recorded_surface == solid.surface_nodes)
        return;
      recorded_surface = solid.surface_nodes;
      node_records.resize(n_own);
      out = node_records.data();
    }
    else if (sparse)
      out = node_records.data() + node_begin[rank];
    else
    {
      own_slaves.resize(n_own);
      out = own_slaves.data();
    }
    const View last_step = view(nullptr);
    parallel::apply_to_subranges(
      std::size_t(0),
      n_own,
      [&](const std::size_t begin, const std::size_t end)
      {
        for (std::size_t k = begin; k < end; ++k)
        {
          const unsigned int n    = solid.surface_nodes[k];
          NodeSlave         &s    = out[k];
          s.global                = solid.global_node_index(n);
          const ContactState last = last_step.last_state_of_local(n);
          s.key                   = last.key;
          s.offset                = last.offset;
          s.gap                   = last.gap;
          for (unsigned int d = 0; d < 3; ++d)
          {
            s.x[d] = solid.position.local_element(3 * n + d);
            s.v[d] = solid.velocity.local_element(3 * n + d);
          }
          s.mass  = solid.mass.local_element(3 * n);
          s.body  = solid.node_body[n];
          s.rank  = rank;
          s.local = n;
        }
      },
      std::size_t(2048));
    nodes_current = true;
    if (n_ranks == 1)
      return;
    if (!sparse)
    {
      all_gather_records(communicator, own_slaves, node_records);
      gathered_counts = counts;
      node_begin.assign(1, 0);
      for (const unsigned int n : counts)
        node_begin.push_back(node_begin.back() + n);
      refresh_valid = false;
      return;
    }
    send_slaves.resize(n_ranks);
    for (unsigned int r = 0; r < n_ranks; ++r)
    {
      send_slaves[r].clear();
      for (const unsigned int k : refresh_for[r])
        send_slaves[r].push_back(out[k]);
    }
    std::vector<int>             received;
    const std::vector<NodeSlave> arriving
      = all_to_all_records(communicator, send_slaves, received);
    std::size_t at = 0;
    for (unsigned int r = 0; r < n_ranks; ++r)
      for (int m = 0; m < received[r]; ++m)
        node_records[requested_from[r][m]] = arriving[at++];
    nodes_current = false;
  }

  void
  ContactSlaves::find_refresh_lists(const MPI_Comm            communicator,
                                    const unsigned int *const candidate_start)
  {
    std::vector<std::vector<unsigned int>> requests(n_ranks);
    requested_from.assign(n_ranks, {});
    for (std::size_t i = 0; i < node_records.size(); ++i)
    {
      const unsigned int owner = node_records[i].rank;
      if (owner != rank && candidate_start[i] != candidate_start[i + 1])
      {
        requested_from[owner].push_back(i);
        requests[owner].push_back(i - node_begin[owner]);
      }
    }
    std::vector<int>                received;
    const std::vector<unsigned int> asked
      = all_to_all_records(communicator, requests, received);
    refresh_for.assign(n_ranks, {});
    std::size_t at = 0;
    for (unsigned int r = 0; r < n_ranks; ++r)
    {
      refresh_for[r].assign(asked.begin() + at,
                            asked.begin() + at + received[r]);
      at += received[r];
    }
    refresh_valid = true;
  }

  ParticleCloud *
  ContactSlaves::gather_particles(const MPI_Comm       communicator,
                                  const ParticleCloud &cloud)
  {
    struct Record
    {
      double        x[3], v[3], mass, offset, gap;
      std::uint64_t key;
    };
    std::vector<Record> mine(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i)
    {
      Record &r = mine[i];
      for (unsigned int d = 0; d < 3; ++d)
      {
        r.x[d] = cloud.position[3 * i + d];
        r.v[d] = cloud.velocity[3 * i + d];
      }
      r.mass   = cloud.mass[i];
      r.offset = cloud.surface_offset[i];
      r.gap    = cloud.surface_gap[i];
      r.key    = cloud.surface_key[i];
    }
    const std::vector<Record> all = all_gather_records(communicator, mine);
    const std::vector<unsigned int> counts
      = all_gather_records(communicator,
                           std::vector<unsigned int>{
                             static_cast<unsigned int>(mine.size())});
    particle_start.assign(1, 0);
    for (const unsigned int n : counts)
      particle_start.push_back(particle_start.back() + n);

    if (!gathered_particles)
      gathered_particles = std::make_shared<ParticleCloud>();
    ParticleCloud    &g = *gathered_particles;
    const std::size_t n = all.size();
    g.position.resize(3 * n);
    g.velocity.resize(3 * n);
    g.force.assign(3 * n, 0.0);
    g.mass.resize(n);
    g.surface_key.resize(n);
    g.surface_offset.resize(n);
    g.surface_gap.resize(n);
    for (std::size_t i = 0; i < n; ++i)
    {
      const Record &r = all[i];
      for (unsigned int d = 0; d < 3; ++d)
      {
        g.position[3 * i + d] = r.x[d];
        g.velocity[3 * i + d] = r.v[d];
      }
      g.mass[i]           = r.mass;
      g.surface_offset[i] = r.offset;
      g.surface_gap[i]    = r.gap;
      g.surface_key[i]    = r.key;
    }
    // Changes whenever any rank's particles do (every change counts up).
    g.revision = Utilities::MPI::sum(cloud.revision, communicator);
    gathered   = true;
    return &g;
  }

  void
  ContactSlaves::scatter_particle_results(ParticleCloud &cloud) const
  {
    const ParticleCloud &g     = *gathered_particles;
    const unsigned int   begin = particle_start[rank];
    for (std::size_t i = 0; i < cloud.size(); ++i)
    {
      for (unsigned int d = 0; d < 3; ++d)
        cloud.force[3 * i + d] += g.force[3 * (begin + i) + d];
      cloud.surface_key[i]    = g.surface_key[begin + i];
      cloud.surface_offset[i] = g.surface_offset[begin + i];
      cloud.surface_gap[i]    = g.surface_gap[begin + i];
    }
  }

  void
  ContactSlaves::save(CheckpointWriter &out) const
  {
    // The nodes' states by field (checkpoints of either layout read the
    // same).
    std::vector<std::uint64_t> key(node_state.size());
    std::vector<double> offset(node_state.size()), gap(node_state.size());
    const View          last_step = view(nullptr);
    for (unsigned int n = 0; n < node_state.size(); ++n)
    {
      const ContactState last = last_step.last_state_of_local(n);
      key[n]                  = last.key;
      offset[n]               = last.offset;
      gap[n]                  = last.gap;
    }
    out.put("contact/node_key", key);
    out.put("contact/node_offset", offset);
    out.put("contact/node_gap", gap);
  }

  void
  ContactSlaves::load(CheckpointReader &in)
  {
    std::vector<std::uint64_t> key;
    std::vector<double>        offset, gap;
    in.get("contact/node_key", key);
    in.get("contact/node_offset", offset);
    in.get("contact/node_gap", gap);
    AssertThrow(offset.size() == key.size() && gap.size() == key.size(),
                ExcMessage("the contact states of the checkpoint do not "
                           "match"));
    steps = 0;
    node_state.resize(key.size());
    for (std::size_t n = 0; n < key.size(); ++n)
      node_state[n] = ContactState{key[n], offset[n], gap[n], steps};
    refresh_valid = false;
  }
} // namespace hyfrac
