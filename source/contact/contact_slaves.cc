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
    static_assert(Touches{}.key[0] == ParticleCloud::no_surface,
                  "a node without contact has no segment");
    static_assert(max_touches == ParticleCloud::surface_touches,
                  "a particle keeps as many touches as a node");
    node_state.assign(solid.n_owned_nodes(), ContactState{});
    node_pressed_at.assign(solid.n_owned_nodes(), 0);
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
    view.recorded_global = recorded_global.data();
    view.node_x          = step_position;
    view.node_v          = step_velocity;
    view.node_m          = step_mass;
    view.states          = node_state.data();
    view.pressed_at      = node_pressed_at.data();
    view.step            = steps;
    view.rank            = rank;
    view.particle_x      = cloud ? cloud->position.data() : nullptr;
    view.particle_v      = cloud ? cloud->velocity.data() : nullptr;
    view.particle_m      = cloud ? cloud->mass.data() : nullptr;
    view.particle_r      = cloud ? cloud->radius.data() : nullptr;
    view.particle_key    = cloud ? cloud->surface_key.data() : nullptr;
    view.particle_offset = cloud ? cloud->surface_offset.data() : nullptr;
    view.particle_gap    = cloud ? cloud->surface_gap.data() : nullptr;
    view.particle_normal = cloud ? cloud->surface_normal.data() : nullptr;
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
      recorded_global.resize(n_own);
      for (std::size_t k = 0; k < n_own; ++k)
        recorded_global[k] = solid.global_node_index(recorded_surface[k]);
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
          const unsigned int n = solid.surface_nodes[k];
          NodeSlave         &s = out[k];
          s.global             = solid.global_node_index(n);
          s.last               = last_step.last_state_of_local(n);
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
    constexpr unsigned int K = max_touches;
    struct Record
    {
      double  x[3], v[3], mass, radius;
      Touches last;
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
      r.radius = cloud.radius[i];
      for (unsigned int c = 0; c < K; ++c)
      {
        r.last.offset[c] = cloud.surface_offset[K * i + c];
        r.last.gap[c]    = cloud.surface_gap[K * i + c];
        r.last.key[c]    = cloud.surface_key[K * i + c];
        for (unsigned int d = 0; d < 3; ++d)
          r.last.normal[c][d] = cloud.surface_normal[3 * (K * i + c) + d];
      }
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
    g.radius.resize(n);
    g.surface_key.resize(K * n);
    g.surface_offset.resize(K * n);
    g.surface_gap.resize(K * n);
    g.surface_normal.resize(3 * K * n);
    for (std::size_t i = 0; i < n; ++i)
    {
      const Record &r = all[i];
      for (unsigned int d = 0; d < 3; ++d)
      {
        g.position[3 * i + d] = r.x[d];
        g.velocity[3 * i + d] = r.v[d];
      }
      g.mass[i]   = r.mass;
      g.radius[i] = r.radius;
      for (unsigned int c = 0; c < K; ++c)
      {
        g.surface_offset[K * i + c] = r.last.offset[c];
        g.surface_gap[K * i + c]    = r.last.gap[c];
        g.surface_key[K * i + c]    = r.last.key[c];
        for (unsigned int d = 0; d < 3; ++d)
          g.surface_normal[3 * (K * i + c) + d] = r.last.normal[c][d];
      }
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
      for (unsigned int c = 0; c < max_touches; ++c)
      {
        const std::size_t at     = max_touches * i + c,
                          from   = max_touches * (begin + i) + c;
        cloud.surface_key[at]    = g.surface_key[from];
        cloud.surface_offset[at] = g.surface_offset[from];
        cloud.surface_gap[at]    = g.surface_gap[from];
        for (unsigned int d = 0; d < 3; ++d)
          cloud.surface_normal[3 * at + d] = g.surface_normal[3 * from + d];
      }
    }
  }

  void
  ContactSlaves::save(CheckpointWriter &out) const
  {
    // The nodes' states by field, max_touches per node (checkpoints of
    // either layout read the same).
    constexpr unsigned int     K = max_touches;
    std::vector<std::uint64_t> key(K * node_state.size());
    std::vector<double>        offset(key.size()), gap(key.size());
    std::vector<float>         normal(3 * key.size());
    const View                 last_step = view(nullptr);
    for (unsigned int n = 0; n < node_state.size(); ++n)
    {
      const Touches last = last_step.last_state_of_local(n);
      for (unsigned int c = 0; c < K; ++c)
      {
        key[K * n + c]    = last.key[c];
        offset[K * n + c] = last.offset[c];
        gap[K * n + c]    = last.gap[c];
        for (unsigned int d = 0; d < 3; ++d)
          normal[3 * (K * n + c) + d] = last.normal[c][d];
      }
    }
    out.put("contact/node_key", key);
    out.put("contact/node_normal", normal);
    out.put("contact/node_offset", offset);
    out.put("contact/node_gap", gap);
  }

  void
  ContactSlaves::load(CheckpointReader &in)
  {
    constexpr unsigned int     K = max_touches;
    std::vector<std::uint64_t> key;
    std::vector<double>        offset, gap;
    std::vector<float>         normal;
    in.get("contact/node_key", key);
    in.get("contact/node_normal", normal);
    in.get("contact/node_offset", offset);
    in.get("contact/node_gap", gap);
    AssertThrow(offset.size() == key.size() && gap.size() == key.size()
                  && normal.size() == 3 * key.size() && key.size() % K == 0,
                ExcMessage("the contact states of the checkpoint do not "
                           "match"));
    steps = 0;
    node_state.resize(key.size() / K);
    // Every node may have been pressed (the states say).
    node_pressed_at.assign(node_state.size(), steps);
    for (std::size_t n = 0; n < node_state.size(); ++n)
    {
      ContactState &state = node_state[n];
      for (unsigned int c = 0; c < K; ++c)
      {
        state.key[c]    = key[K * n + c];
        state.offset[c] = offset[K * n + c];
        state.gap[c]    = gap[K * n + c];
        for (unsigned int d = 0; d < 3; ++d)
          state.normal[c][d] = normal[3 * (K * n + c) + d];
      }
      state.step = steps;
    }
    refresh_valid = false;
  }
} // namespace hyfrac
