#include <deal.II/base/exceptions.h>
#include <deal.II/base/mpi.h>
#include <hyfrac/base/checkpoint_archive.h>
#include <hyfrac/contact/boundary_surface.h>
#include <hyfrac/solid/solid_model.h>

namespace hyfrac
{
  using dealii::numbers::invalid_unsigned_int;

  void
  BoundarySurface::build(const SolidModel &solid)
  {
    segment_list.clear();
    free_slots.clear();
    n_live = 0;
    segment_of_face.assign(4 * solid.n_elements(), invalid_unsigned_int);
    segments_at_node.assign(solid.n_local_nodes(), 0);
    const auto &cells = solid.global_cells;
    for (unsigned int e = 0; e < solid.n_elements(); ++e)
      for (unsigned int k = 0; k < 4; ++k)
        if (cells.neighbours[solid.element_global_index[e]][k]
            == invalid_unsigned_int)
          add(solid, e, k);
    changes = 0;
  }

  void
  BoundarySurface::add(const SolidModel  &solid,
                       const unsigned int e,
                       const unsigned int k)
  {
    const auto &c = solid.connectivity[e];
    Segment     s{{{c[(k + 1) % 4], c[(k + 2) % 4], c[(k + 3) % 4]}},
              e,
              k,
              {},
              4 * std::uint64_t(solid.element_global_index[e]) + k};
    // Outward: the normal (b - a) x (c - a) points away from the vertex
    // opposite the face, in the reference configuration (elements are
    // positively oriented there).
    const double *x = solid.reference_position.data();
    const auto    p = [&](const unsigned int n, const unsigned int d)
    { return x[3 * n + d] - x[3 * s.nodes[0] + d]; };
    double ab[3], ac[3], ao[3];
    for (unsigned int d = 0; d < 3; ++d)
    {
      ab[d] = p(s.nodes[1], d);
      ac[d] = p(s.nodes[2], d);
      ao[d] = p(c[k], d);
    }
    const double towards_opposite = ao[0] * (ab[1] * ac[2] - ab[2] * ac[1])
                                    + ao[1] * (ab[2] * ac[0] - ab[0] * ac[2])
                                    + ao[2] * (ab[0] * ac[1] - ab[1] * ac[0]);
    if (towards_opposite > 0)
      std::swap(s.nodes[1], s.nodes[2]);
    for (unsigned int i = 0; i < 3; ++i)
      s.global_nodes[i] = solid.global_node_index(s.nodes[i]);
    // A free slot first: the indices of the other segments never change,
    // so the contact's candidate lists survive a failure.
    if (free_slots.empty())
    {
      segment_of_face[4 * e + k] = segment_list.size();
      segment_list.push_back(s);
    }
    else
    {
      segment_of_face[4 * e + k]      = free_slots.back();
      segment_list[free_slots.back()] = s;
      free_slots.pop_back();
    }
    ++n_live;
    for (const unsigned int n : s.nodes)
      ++segments_at_node[n];
  }

  void
  BoundarySurface::remove(const unsigned int e, const unsigned int k)
  {
    const unsigned int i = segment_of_face[4 * e + k];
    if (i == invalid_unsigned_int)
      return;
    for (const unsigned int n : segment_list[i].nodes)
      --segments_at_node[n];
    // The slot stays, empty, until a new segment takes it (last freed,
    // first taken): the order is a function of the failure history, the
    // same on any number of threads.
    segment_list[i].element    = invalid_unsigned_int;
    segment_list[i].key        = no_key;
    segment_of_face[4 * e + k] = invalid_unsigned_int;
    free_slots.push_back(i);
    --n_live;
  }

  bool
  BoundarySurface::remove_cells(SolidModel                      &solid,
                                const std::vector<unsigned int> &newly_failed)
  {
    const auto &cells = solid.global_cells;
    for (const unsigned int g : newly_failed)
    {
      if (const unsigned int e = cells.local_element[g];
          e != invalid_unsigned_int)
        for (unsigned int k = 0; k < 4; ++k)
          remove(e, k);
      // The faces it covered on intact neighbours of this rank come in.
      for (const unsigned int g2 : cells.neighbours[g])
      {
        if (g2 == invalid_unsigned_int)
          continue;
        const unsigned int e2 = cells.local_element[g2];
        if (e2 == invalid_unsigned_int || solid.material_state.failed[e2] != 0)
          continue;
        for (unsigned int k2 = 0; k2 < 4; ++k2)
          if (cells.neighbours[g2][k2] == g)
            add(solid, e2, k2);
      }
    }
    ++changes;
    // A node may be on segments of other ranks only: the counts are summed
    // at the owners.
    SolidModel::Vector count;
    count.reinit(solid.mass);
    for (unsigned int n = 0; n < solid.n_local_nodes(); ++n)
      count.local_element(3 * n) = segments_at_node[n];
    count.compress(dealii::VectorOperation::add);
    std::vector<unsigned int> nodes;
    for (unsigned int n = 0; n < solid.n_owned_nodes(); ++n)
      if (count.local_element(3 * n) > 0)
        nodes.push_back(n);
    if (nodes == solid.surface_nodes)
      return false;
    solid.surface_nodes = std::move(nodes);
    return true;
  }

  unsigned int
  BoundarySurface::index_of(const SolidModel   &solid,
                            const std::uint64_t key) const
  {
    const unsigned int e = solid.global_cells.local_element[key / 4];
    return e == invalid_unsigned_int ? invalid_unsigned_int
                                     : segment_of_face[4 * e + key % 4];
  }

  void
  BoundarySurface::save(CheckpointWriter &out) const
  {
    out.put("surface/segments", segment_list);
    out.put("surface/segment_of_face", segment_of_face);
    out.put("surface/segments_at_node", segments_at_node);
    out.put("surface/changes", changes);
    out.put("surface/free_slots", free_slots);
    out.put("surface/n_live", n_live);
  }

  void
  BoundarySurface::load(CheckpointReader &in)
  {
    in.get("surface/segments", segment_list);
    in.get("surface/segment_of_face", segment_of_face);
    in.get("surface/segments_at_node", segments_at_node);
    in.get("surface/changes", changes);
    in.get("surface/free_slots", free_slots);
    in.get("surface/n_live", n_live);
  }
} // namespace hyfrac
