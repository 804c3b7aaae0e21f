#include <algorithm>
#include <cstdio>
#include <deal.II/base/utilities.h>
#include <filesystem>
#include <hyfrac/base/all_gather.h>
#include <hyfrac/output/snapshot.h>
#include <hyfrac/output/snapshot_writer.h>
#include <hyfrac/particles/particle_cloud.h>
#include <hyfrac/solid/solid_model.h>

namespace hyfrac
{
  using namespace dealii;

  namespace
  {
    struct NodeRecord
    {
      unsigned int global;
      unsigned int body;
      double       reference[3];
      double       position[3];
      double       velocity[3];
      double       damage;
    };

    struct CellRecord
    {
      unsigned int global;
      unsigned int nodes[4];
      unsigned int body;
      unsigned int failed;
      double       damage;
    };
  } // namespace

  SnapshotWriter::SnapshotWriter(const std::string &directory,
                                 const MPI_Comm     communicator,
                                 const bool         fresh_start)
      : directory(directory + "/snapshots")
      , communicator(communicator)
  {
    if (Utilities::MPI::this_mpi_process(communicator) == 0)
    {
      std::filesystem::create_directories(this->directory);
      // Snapshots of an earlier run in the same directory would join this
      // run's series (the reconstruction lists the directory): they go.
      // A resumed run keeps them: it continues their series.
      for (const auto &entry :
           std::filesystem::directory_iterator(this->directory))
      {
        if (!fresh_start)
          break;
        const std::string name = entry.path().filename().string();
        if (name.rfind("snapshot-", 0) == 0)
          std::filesystem::remove(entry.path());
      }
    }
    MPI_Barrier(communicator);
  }

  void
  SnapshotWriter::write(
    const SolidModel                                 &solid,
    const LinearAlgebra::distributed::Vector<double> &velocity,
    const ParticleCloud                              *cloud,
    const std::vector<double>                        *particle_velocity,
    const std::string                                &conversion_rule,
    const double                                      time,
    const unsigned int                                step,
    const unsigned int                                frame) const
  {
    // The damage at a vertex: the mean over the elements around it,
    // weighted by their reference volume, a failed element counting as 1
    // (broken; a brittle material has no damage variable before it fails),
    // so that the field shows where the body broke.
    LinearAlgebra::distributed::Vector<double> weighted(solid.mass),
      weight(solid.mass);
    weighted = 0;
    weight   = 0;
    std::vector<CellRecord> cells(solid.n_elements());
    for (unsigned int e = 0; e < solid.n_elements(); ++e)
    {
      CellRecord &c = cells[e];
      c.global      = solid.element_global_index[e];
      c.body        = solid.element_body[e];
      c.failed      = solid.material_state.is_failed(e);
      c.damage      = solid.can_fail() ? solid.material_state.damage[e] : 0.0;
      const double phi = c.failed ? 1 : c.damage;
      for (unsigned int k = 0; k < 4; ++k)
      {
        const unsigned int n = solid.connectivity[e][k];
        c.nodes[k]           = solid.global_node_index(n);
        weighted.local_element(3 * n) += solid.reference_volume[e] * phi;
        weight.local_element(3 * n) += solid.reference_volume[e];
      }
    }
    weighted.compress(VectorOperation::add);
    weight.compress(VectorOperation::add);

    std::vector<NodeRecord> nodes(solid.n_owned_nodes());
    for (unsigned int n = 0; n < solid.n_owned_nodes(); ++n)
    {
      NodeRecord &r = nodes[n];
      r.global      = solid.global_node_index(n);
      r.body        = solid.node_body[n];
      for (unsigned int d = 0; d < 3; ++d)
      {
        r.reference[d] = solid.reference_position[3 * n + d];
        r.position[d]  = solid.position.local_element(3 * n + d);
        r.velocity[d]  = velocity.local_element(3 * n + d);
      }
      const double w = weight.local_element(3 * n);
      r.damage       = w > 0 ? weighted.local_element(3 * n) / w : 0;
    }

    if (Utilities::MPI::n_mpi_processes(communicator) > 1)
    {
      nodes = all_gather_records(communicator, nodes);
      cells = all_gather_records(communicator, cells);
    }
    if (Utilities::MPI::this_mpi_process(communicator) != 0)
      return;

    Snapshot s;
    s.time            = time;
    s.step            = step;
    s.frame           = frame;
    s.conversion_rule = conversion_rule;
    std::sort(nodes.begin(),
              nodes.end(),
              [](const auto &a, const auto &b) { return a.global < b.global; });
    std::sort(cells.begin(),
              cells.end(),
              [](const auto &a, const auto &b) { return a.global < b.global; });
    for (const NodeRecord &r : nodes)
    {
      for (unsigned int d = 0; d < 3; ++d)
      {
        s.node_reference_position.push_back(r.reference[d]);
        s.node_position.push_back(r.position[d]);
        s.node_velocity.push_back(r.velocity[d]);
      }
      s.node_damage.push_back(r.damage);
      s.node_body.push_back(r.body);
    }
    for (const CellRecord &c : cells)
    {
      s.cell_nodes.insert(s.cell_nodes.end(), c.nodes, c.nodes + 4);
      s.cell_body.push_back(c.body);
      s.cell_failed.push_back(c.failed);
      s.cell_damage.push_back(c.damage);
    }

    if (cloud != nullptr)
    {
      const ParticleCloud &c      = *cloud;
      const auto           origin = [](const std::uint64_t id) -> unsigned int
      {
        return id >= ParticleCloud::element_id_offset
                 ? id - ParticleCloud::element_id_offset
                 : id;
      };
      for (std::size_t i = 0; i < c.size(); ++i)
        s.particle_origin.push_back(origin(c.id[i]));
      s.particle_body               = c.body;
      s.particle_position           = c.position;
      s.particle_velocity           = *particle_velocity;
      s.particle_reference_position = c.reference_position;
      s.particle_birth_position     = c.birth_position;
      s.particle_birth_frame        = c.birth_frame;
      s.particle_birth_time         = c.birth_time;
      s.particle_mass               = c.mass;
      s.particle_volume             = c.volume;
      s.particle_radius             = c.radius;
      s.particle_pressure           = c.pressure;
      s.particle_damage             = c.damage;
      for (std::size_t i = 0; i < c.merged_id.size(); ++i)
      {
        s.merged_origin.push_back(origin(c.merged_id[i]));
        s.merged_into.push_back(origin(c.merged_into[i]));
      }
    }

    char name[32];
    std::snprintf(name, sizeof(name), "/snapshot-%05u.h5", frame);
    s.write(directory + name);
  }
} // namespace hyfrac
