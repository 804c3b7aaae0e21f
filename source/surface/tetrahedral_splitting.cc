#include <algorithm>
#include <cmath>
#include <hyfrac/base/input_error.h>
#include <hyfrac/base/small_matrix.h>
#include <hyfrac/output/snapshot.h>
#include <hyfrac/surface/tetrahedral_splitting.h>
#include <hyfrac/surface/triangle_frame.h>
#include <numeric>
#include <unordered_map>

namespace hyfrac
{
  namespace
  {
    using small_matrix::cross;
    using small_matrix::dot;
    using small_matrix::minus;
    using small_matrix::norm;

    Vec3
    at(const std::vector<double> &v, const std::size_t i)
    {
      return {{v[3 * i], v[3 * i + 1], v[3 * i + 2]}};
    }

    std::uint64_t
    edge_key(const unsigned int a, const unsigned int b)
    {
      return (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b);
    }

    /// Union-find with path halving.
    struct DisjointSets
    {
      std::vector<unsigned int> parent;
      explicit DisjointSets(const std::size_t n)
          : parent(n)
      {
        std::iota(parent.begin(), parent.end(), 0u);
      }
      unsigned int
      find(unsigned int i)
      {
        while (parent[i] != i)
          i = parent[i] = parent[parent[i]];
        return i;
      }
      void
      join(const unsigned int a, const unsigned int b)
      {
        const unsigned int ra = find(a), rb = find(b);
        // The lower root wins: pieces are numbered by their lowest node.
        if (ra < rb)
          parent[rb] = ra;
        else
          parent[ra] = rb;
      }
    };

    /// The three vertices of the face opposite local vertex m.
    std::array<unsigned int, 3>
    face_vertices(const unsigned int m)
    {
      static constexpr unsigned int f[4][3]
        = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};
      return {{f[m][0], f[m][1], f[m][2]}};
    }
  } // namespace

  TetMesh::TetMesh(const Snapshot &s)
      : cells(s.n_cells())
      , neighbours(s.n_cells())
      , n_nodes(s.n_nodes())
  {
    if (n_nodes >= (1u << 21))
      throw InputError("the surface reconstruction handles meshes of up to "
                       "2097151 nodes, this one has "
                       + std::to_string(n_nodes));
    std::unordered_map<std::uint64_t, std::pair<unsigned int, unsigned int>>
      open_faces;
    open_faces.reserve(2 * s.n_cells());
    for (unsigned int c = 0; c < cells.size(); ++c)
      for (unsigned int k = 0; k < 4; ++k)
      {
        cells[c][k]      = s.cell_nodes[4 * c + k];
        neighbours[c][k] = none;
      }
    for (unsigned int c = 0; c < cells.size(); ++c)
      for (unsigned int m = 0; m < 4; ++m)
      {
        std::array<std::uint64_t, 3> v;
        const auto                   f = face_vertices(m);
        for (unsigned int i = 0; i < 3; ++i)
          v[i] = cells[c][f[i]];
        std::sort(v.begin(), v.end());
        // 21 bits per node: meshes of up to 2 million nodes.
        const std::uint64_t key   = (v[0] << 42) | (v[1] << 21) | v[2];
        const auto [it, inserted] = open_faces.try_emplace(key, c, m);
        if (!inserted)
        {
          neighbours[c][m]                                = it->second.first;
          neighbours[it->second.first][it->second.second] = c;
          open_faces.erase(it);
        }
      }

    cell_faces.resize(cells.size());
    for (unsigned int c = 0; c < cells.size(); ++c)
      for (unsigned int m = 0; m < 4; ++m)
      {
        const unsigned int n = neighbours[c][m];
        if (n != none && n < c)
        {
          // The neighbour numbered it: find the face there.
          for (unsigned int k = 0; k < 4; ++k)
            if (neighbours[n][k] == c)
              cell_faces[c][m] = cell_faces[n][k];
        }
        else
          cell_faces[c][m] = n_faces++;
      }

    std::unordered_map<std::uint64_t, unsigned int> edge_index;
    edge_index.reserve(2 * cells.size());
    cell_edges.resize(cells.size());
    for (unsigned int c = 0; c < cells.size(); ++c)
      for (unsigned int i = 0; i < 4; ++i)
        for (unsigned int j = i + 1; j < 4; ++j)
        {
          const unsigned int a = std::min(cells[c][i], cells[c][j]);
          const unsigned int b = std::max(cells[c][i], cells[c][j]);
          const auto [it, inserted]
            = edge_index.try_emplace(edge_key(a, b), edge_nodes.size());
          if (inserted)
            edge_nodes.push_back({{a, b}});
          cell_edges[c][local_edge(i, j)] = it->second;
        }
  }

  bool
  TetMesh::matches(const Snapshot &s) const
  {
    if (s.n_cells() != cells.size() || s.n_nodes() != n_nodes)
      return false;
    for (std::size_t c = 0; c < cells.size(); ++c)
      for (unsigned int k = 0; k < 4; ++k)
        if (s.cell_nodes[4 * c + k] != cells[c][k])
          return false;
    return true;
  }

  SplitPoints::SplitPoints(const Mode mode, const double threshold)
      : mode(mode)
      , threshold(threshold)
  {
  }

  void
  SplitPoints::record(const Snapshot &s, const TetMesh &mesh)
  {
    seen_failed.resize(mesh.cells.size(), 0);
    fixed.resize(mesh.edge_nodes.size(), 0);
    lower_to_higher.resize(mesh.edge_nodes.size(), 0.5);
    for (std::size_t c = 0; c < mesh.cells.size(); ++c)
      if (s.cell_failed[c] && !seen_failed[c])
      {
        seen_failed[c] = 1;
        for (const unsigned int e : mesh.cell_edges[c])
          if (!fixed[e])
          {
            fixed[e]       = 1;
            const double a = s.node_damage[mesh.edge_nodes[e][0]];
            const double b = s.node_damage[mesh.edge_nodes[e][1]];
            if (mode == Mode::damage && (a - threshold) * (b - threshold) < 0)
              lower_to_higher[e]
                = std::clamp((threshold - a) / (b - a), 0.1, 0.9);
          }
      }
  }

  SplitCase
  classify(const std::array<unsigned int, 4> &classes)
  {
    std::array<unsigned int, 4> sizes{};
    unsigned int                n_classes = 0;
    for (unsigned int k = 0; k < 4; ++k)
    {
      bool seen = false;
      for (unsigned int j = 0; j < k; ++j)
        seen = seen || classes[j] == classes[k];
      if (seen)
        continue;
      for (unsigned int j = k; j < 4; ++j)
        sizes[n_classes] += classes[j] == classes[k];
      ++n_classes;
    }
    switch (n_classes)
    {
      case 1:
        return SplitCase::whole;
      case 2:
        return std::max(sizes[0], sizes[1]) == 3 ? SplitCase::three_one
                                                 : SplitCase::two_two;
      case 3:
        return SplitCase::two_one_one;
      default:
        return SplitCase::one_one_one_one;
    }
  }

  namespace
  {
    /**
     * One frame's dynamic tetrahedral splitting (split_tetrahedra()), in
     * its steps: the pieces and who owns each corner region; the split
     * edges and the base triangles; then cell by cell the surface triangles
     * of every piece, with the points they share made once per entity
     * (vertex, edge, face, centre) and piece; last, triangles and points
     * grouped by piece.
     */
    class Splitter
    {
    public:
      Splitter(const Snapshot &s, const TetMesh &mesh, const SplitPoints &split)
          : s(s)
          , mesh(mesh)
          , split(split)
          , cells(mesh.cells)
          , n_nodes(mesh.n_nodes)
          , n_cells(mesh.cells.size())
          , element_rule(s.conversion_rule == "element")
      {
      }

      FragmentSurfaces
      run()
      {
        find_pieces();
        mark_split_edges();
        if (!element_rule)
          find_base_faces();
        prepare_points();
        for (unsigned int c = 0; c < n_cells; ++c)
          split_cell(c);
        group_by_piece();
        return std::move(out);
      }

    private:
      static constexpr unsigned int none = TetMesh::none;

      /// A cell's points of one piece: the piece's virtual tetrahedron in
      /// the cell, made when the first point needs it.
      struct CellPoints
      {
        unsigned int        c, p;
        std::array<Vec3, 4> y;
        bool                placed = false;
      };
      /// What a cell's points are made from: its vertices, the barycentric
      /// weights of its split points, its pieces' virtual tetrahedra.
      struct Cell
      {
        unsigned int                          c;
        const std::array<unsigned int, 4>    &v;
        std::array<std::array<double, 4>, 16> edge_w; ///< [4 i + j]
        std::array<double, 4>                 centre_w;
        std::vector<CellPoints>               per_piece;
      };

      bool
      failed(const unsigned int c) const
      {
        return s.cell_failed[c];
      }
      Vec3
      X(const unsigned int n) const
      {
        return at(s.node_reference_position, n);
      }
      Vec3
      x(const unsigned int n) const
      {
        return at(s.node_position, n);
      }
      /// The piece that vertex k's corner region of cell c belongs to.
      unsigned int
      owner(const unsigned int c, const unsigned int k) const
      {
        if (element_rule && failed(c))
          return owner_of_cell[c];
        return owner_of_node[cells[c][k]];
      }
      bool
      is_split(const unsigned int c,
               const unsigned int i,
               const unsigned int j) const
      {
        return split_edge[mesh.cell_edges[c][TetMesh::local_edge(i, j)]] != 0;
      }

      /// The pieces of the intact mesh (its cells joined through shared
      /// nodes) and of the particles; which piece owns each node (node
      /// rule) or each failed cell (element rule).
      void
      find_pieces()
      {
        intact_cells_at.assign(n_nodes, 0);
        DisjointSets sets(n_nodes);
        for (std::size_t c = 0; c < n_cells; ++c)
          if (!failed(c))
            for (unsigned int k = 0; k < 4; ++k)
            {
              ++intact_cells_at[cells[c][k]];
              sets.join(cells[c][0], cells[c][k]);
            }
        owner_of_node.assign(n_nodes, none);
        std::vector<unsigned int> root_piece(n_nodes, none);
        for (unsigned int n = 0; n < n_nodes; ++n)
          if (intact_cells_at[n] > 0)
          {
            unsigned int &piece = root_piece[sets.find(n)];
            if (piece == none)
            {
              piece = out.pieces.size();
              out.pieces.push_back(
                {FragmentSurfaces::Piece::Kind::body, s.node_body[n], n});
            }
            owner_of_node[n] = piece;
          }
        n_body_pieces = out.pieces.size();

        std::unordered_map<unsigned int, unsigned> particle_of_origin;
        for (unsigned int p = 0; p < s.n_particles(); ++p)
        {
          out.pieces.push_back({FragmentSurfaces::Piece::Kind::particle,
                                s.particle_body[p],
                                s.particle_origin[p]});
          particle_of_origin[s.particle_origin[p]] = p;
        }
        if (element_rule)
        {
          owner_of_cell.assign(n_cells, none);
          for (unsigned int p = 0; p < s.n_particles(); ++p)
            owner_of_cell[s.particle_origin[p]] = n_body_pieces + p;
          return;
        }
        for (unsigned int p = 0; p < s.n_particles(); ++p)
          if (intact_cells_at[s.particle_origin[p]] == 0)
            owner_of_node[s.particle_origin[p]] = n_body_pieces + p;
        for (std::size_t m = 0; m < s.merged_origin.size(); ++m)
          if (const auto host = particle_of_origin.find(s.merged_into[m]);
              host != particle_of_origin.end()
              && intact_cells_at[s.merged_origin[m]] == 0)
            owner_of_node[s.merged_origin[m]] = n_body_pieces + host->second;
      }

      /// Edges of voided cells are split; the rest of the intact surface
      /// keeps its own triangles.
      void
      mark_split_edges()
      {
        split_edge.assign(mesh.edge_nodes.size(), 0);
        for (std::size_t c = 0; c < n_cells; ++c)
          if (failed(c))
            for (const unsigned int e : mesh.cell_edges[c])
              split_edge[e] = 1;
      }

      /// Base triangles for the node rule: the boundary faces (faces of
      /// intact cells with no intact cell across), the first one at each
      /// node and at each edge. Faces between intact and voided cells
      /// first; the mesh's own boundary serves where no such face touches
      /// the node.
      void
      find_base_faces()
      {
        base_at_node.assign(n_nodes, none);
        base_at_edge.assign(mesh.edge_nodes.size(), none);
        for (const bool towards_voided : {true, false})
          for (std::size_t c = 0; c < n_cells; ++c)
            if (!failed(c))
              for (unsigned int m = 0; m < 4; ++m)
              {
                const unsigned int n = mesh.neighbours[c][m];
                if (towards_voided ? !(n != none && failed(n)) : n != none)
                  continue;
                const auto                  f = face_vertices(m);
                std::array<unsigned int, 3> v{
                  {cells[c][f[0]], cells[c][f[1]], cells[c][f[2]]}};
                const unsigned int index = boundary_faces.size();
                boundary_faces.push_back(v);
                for (unsigned int i = 0; i < 3; ++i)
                {
                  if (base_at_node[v[i]] == none)
                    base_at_node[v[i]] = index;
                  unsigned int &at
                    = base_at_edge[mesh.cell_edges[c][TetMesh::local_edge(
                      f[i], f[(i + 1) % 3])]];
                  if (at == none)
                    at = index;
                }
              }
      }

      /// The virtual tetrahedron of piece p in cell c: where p draws the
      /// cell.
      std::array<Vec3, 4>
      virtual_cell(const unsigned int c, const unsigned int p) const
      {
        const auto         &v = cells[c];
        std::array<Vec3, 4> y;
        if (p >= n_body_pieces)
        {
          // A particle: its neighbourhood as it was at birth, carried
          // rigidly.
          const unsigned int i  = p - n_body_pieces;
          const Vec3         xp = at(s.particle_position, i);
          const Vec3         x0 = at(s.particle_reference_position, i);
          const double      *f  = &s.particle_birth_frame[9 * i];
          for (unsigned int k = 0; k < 4; ++k)
          {
            const Vec3 d = minus(X(v[k]), x0);
            for (unsigned int r = 0; r < 3; ++r)
              y[k][r] = xp[r] + f[3 * r] * d[0] + f[3 * r + 1] * d[1]
                        + f[3 * r + 2] * d[2];
          }
          return y;
        }
        std::vector<unsigned int> members;
        for (unsigned int k = 0; k < 4; ++k)
          if (owner_of_node[v[k]] == p)
            members.push_back(k);
        if (!failed(c) || members.size() == 4)
        {
          for (unsigned int k = 0; k < 4; ++k)
            y[k] = x(v[k]);
          return y;
        }
        const std::array<unsigned int, 3> base = base_triangle(c, members);
        for (const unsigned int k : members)
          y[k] = x(v[k]);
        if (base[0] == none)
        {
          // No boundary face at all: carried by the first member's motion.
          const Vec3 shift = minus(x(v[members[0]]), X(v[members[0]]));
          for (unsigned int k = 0; k < 4; ++k)
            if (owner_of_node[v[k]] != p)
              for (unsigned int r = 0; r < 3; ++r)
                y[k][r] = X(v[k])[r] + shift[r];
          return y;
        }
        const TriangleFrame t0(X(base[0]), X(base[1]), X(base[2]));
        const TriangleFrame t(x(base[0]), x(base[1]), x(base[2]));
        const double        k_ratio = t.perimeter / t0.perimeter;
        for (unsigned int k = 0; k < 4; ++k)
          if (owner_of_node[v[k]] != p)
          {
            // dd0 in the initial triangle's frame, back out through the
            // deformed one: dd_t = k R_t^T R_0 dd_0.
            const Vec3 d0 = minus(X(v[k]), t0.centre);
            Vec3       local;
            for (unsigned int r = 0; r < 3; ++r)
              local[r] = t0.axes[3 * r] * d0[0] + t0.axes[3 * r + 1] * d0[1]
                         + t0.axes[3 * r + 2] * d0[2];
            for (unsigned int r = 0; r < 3; ++r)
              y[k][r] = t.centre[r]
                        + k_ratio
                            * (t.axes[r] * local[0] + t.axes[3 + r] * local[1]
                               + t.axes[6 + r] * local[2]);
          }
        return y;
      }

      /// The base triangle of a piece in cell @p c (equations 12-14), from
      /// the local vertices @p members it owns there: the cell's own face
      /// when three of its nodes are in the piece, else a boundary face
      /// through the piece's edge, else through its node; none if there is
      /// none.
      std::array<unsigned int, 3>
      base_triangle(const unsigned int               c,
                    const std::vector<unsigned int> &members) const
      {
        const auto                 &v = cells[c];
        std::array<unsigned int, 3> base{{none, none, none}};
        if (members.size() == 3)
          return {{v[members[0]], v[members[1]], v[members[2]]}};
        unsigned int face = none;
        if (members.size() == 2)
          face
            = base_at_edge[mesh.cell_edges[c][TetMesh::local_edge(members[0],
                                                                  members[1])]];
        for (unsigned int i = 0; i < members.size() && face == none; ++i)
          face = base_at_node[v[members[i]]];
        if (face != none)
          base = boundary_faces[face];
        return base;
      }

      /// Points by what they are: a chain of (piece, point) per vertex,
      /// edge, face and centre of the mesh; most have one or two pieces.
      void
      prepare_points()
      {
        std::size_t n_failed = 0;
        for (std::size_t c = 0; c < n_cells; ++c)
          n_failed += failed(c);
        first_edge   = n_nodes;
        first_face   = first_edge + mesh.edge_nodes.size();
        first_centre = first_face + mesh.n_faces;
        chain_head.assign(first_centre + n_cells, none);
        links.reserve(20 * n_failed + 4 * boundary_faces.size());
        point_piece.reserve(links.capacity());
        out.points.reserve(3 * links.capacity());
        out.point_damage.reserve(links.capacity());
        triangles.reserve(30 * n_failed + 2 * boundary_faces.size());
        triangle_piece.reserve(triangles.capacity());
      }

      /// The point of @p entity in piece cp.p, at the weights @p w of the
      /// piece's virtual cell; made by the first cell that asks for it.
      __attribute__((always_inline)) unsigned int
      point(CellPoints                  &cp,
            const std::size_t            entity,
            const std::array<double, 4> &w)
      {
        for (unsigned int l = chain_head[entity]; l != none; l = links[l].next)
          if (links[l].piece == cp.p)
            return links[l].point;
        const unsigned int next = out.point_damage.size();
        links.push_back({cp.p, next, chain_head[entity]});
        chain_head[entity] = links.size() - 1;
        if (!cp.placed)
        {
          cp.y      = virtual_cell(cp.c, cp.p);
          cp.placed = true;
        }
        double damage = 0;
        for (unsigned int r = 0; r < 3; ++r)
          out.points.push_back(w[0] * cp.y[0][r] + w[1] * cp.y[1][r]
                               + w[2] * cp.y[2][r] + w[3] * cp.y[3][r]);
        for (unsigned int k = 0; k < 4; ++k)
          damage += w[k] * s.node_damage[cells[cp.c][k]];
        out.point_damage.push_back(damage);
        point_piece.push_back(cp.p);
        return next;
      }

      /// A triangle of piece @p p, as it comes (sorted by piece at the end).
      void
      emit(const unsigned int p, const std::array<unsigned int, 3> &t)
      {
        triangles.push_back(t);
        triangle_piece.push_back(p);
      }

      /// Barycentric weights of the split points of cell @p c.
      Cell
      cell_weights(const unsigned int c) const
      {
        const auto &v = cells[c];
        Cell        cell{c, v, {}, {}, {}};
        for (unsigned int i = 0; i < 4; ++i)
          for (unsigned int j = 0; j < 4; ++j)
            if (i != j)
            {
              cell.edge_w[4 * i + j] = {};
              const double t
                = v[i] < v[j]
                    ? split.from_lower(
                      mesh.cell_edges[c][TetMesh::local_edge(i, j)])
                    : 1
                        - split.from_lower(
                          mesh.cell_edges[c][TetMesh::local_edge(i, j)]);
              cell.edge_w[4 * i + j][i] = 1 - t;
              cell.edge_w[4 * i + j][j] = t;
            }
        cell.centre_w = {};
        for (unsigned int m = 0; m < 4; ++m)
        {
          const auto f = face_vertices(m);
          const auto w = face_w(cell, f[0], f[1], f[2]);
          for (unsigned int r = 0; r < 4; ++r)
            cell.centre_w[r] += 0.25 * w[r];
        }
        cell.per_piece.reserve(4); // at most four: references stay valid
        return cell;
      }
      __attribute__((always_inline)) static std::array<double, 4>
      face_w(const Cell        &cell,
             const unsigned int a,
             const unsigned int b,
             const unsigned int d)
      {
        std::array<double, 4> w{};
        for (unsigned int r = 0; r < 4; ++r)
          w[r] = (cell.edge_w[4 * a + b][r] + cell.edge_w[4 * b + d][r]
                  + cell.edge_w[4 * d + a][r])
                 / 3;
        return w;
      }
      __attribute__((always_inline)) static CellPoints &
      cell_points(Cell &cell, const unsigned int p)
      {
        for (auto &cp : cell.per_piece)
          if (cp.p == p)
            return cp;
        cell.per_piece.push_back({cell.c, p, {}, false});
        return cell.per_piece.back();
      }
      __attribute__((always_inline)) unsigned int
      vertex_pt(Cell &cell, CellPoints &cp, const unsigned int k)
      {
        std::array<double, 4> w{};
        w[k] = 1;
        return point(cp, cell.v[k], w);
      }
      __attribute__((always_inline)) unsigned int
      edge_pt(Cell              &cell,
              CellPoints        &cp,
              const unsigned int i,
              const unsigned int j)
      {
        return point(cp,
                     first_edge
                       + mesh.cell_edges[cell.c][TetMesh::local_edge(i, j)],
                     cell.edge_w[4 * i + j]);
      }
      __attribute__((always_inline)) unsigned int
      face_pt(Cell              &cell,
              CellPoints        &cp,
              const unsigned int a,
              const unsigned int b,
              const unsigned int d)
      {
        return point(cp,
                     first_face + mesh.cell_faces[cell.c][6 - a - b - d],
                     face_w(cell, a, b, d));
      }
      __attribute__((always_inline)) unsigned int
      centre_pt(Cell &cell, CellPoints &cp)
      {
        return point(cp, first_centre + cell.c, cell.centre_w);
      }

      /// The surface triangles that cell @p c contributes: on its faces
      /// (an exposed intact cell, or a voided one), and inside a voided
      /// one between the corner regions of different pieces.
      void
      split_cell(const unsigned int c)
      {
        if (!failed(c))
        {
          bool exposed = false;
          for (unsigned int m = 0; m < 4; ++m)
            exposed = exposed || mesh.neighbours[c][m] == none
                      || (element_rule && failed(mesh.neighbours[c][m]));
          if (!exposed)
            return;
        }
        std::array<unsigned int, 4> o;
        for (unsigned int k = 0; k < 4; ++k)
          o[k] = owner(c, k);
        if (failed(c))
        {
          std::array<unsigned int, 4> classes = o;
          for (unsigned int k = 0; k < 4; ++k)
            if (classes[k] == none)
              classes[k] = none - 1 - k; // a lost vertex is a class of its own
          ++out.split_cases[static_cast<unsigned int>(classify(classes))];
        }
        Cell       cell     = cell_weights(c);
        const Vec3 centroid = [&]
        {
          Vec3 mean{};
          for (unsigned int k = 0; k < 4; ++k)
            for (unsigned int r = 0; r < 3; ++r)
              mean[r] += 0.25 * X(cells[c][k])[r];
          return mean;
        }();
        for (unsigned int m = 0; m < 4; ++m)
          split_face(cell, o, centroid, m);
        if (failed(c))
          split_inside(cell, o);
      }

      /// The face opposite local vertex @p m of the cell (of reference
      /// @p centroid): the part of each vertex whose piece differs across
      /// the face.
      void
      split_face(Cell                              &cell,
                 const std::array<unsigned int, 4> &o,
                 const Vec3                        &centroid,
                 const unsigned int                 m)
      {
        const unsigned int c = cell.c;
        const auto        &v = cell.v;
        auto               f = face_vertices(m);
        // Outward order in the reference configuration.
        if (dot(cross(minus(X(v[f[1]]), X(v[f[0]])),
                      minus(X(v[f[2]]), X(v[f[0]]))),
                minus(X(v[f[0]]), centroid))
            < 0)
          std::swap(f[1], f[2]);
        const unsigned int          n = mesh.neighbours[c][m];
        std::array<unsigned int, 3> across{{none, none, none}};
        if (n != none)
          for (unsigned int i = 0; i < 3; ++i)
            for (unsigned int k = 0; k < 4; ++k)
              if (cells[n][k] == v[f[i]])
                across[i] = owner(n, k);
        if (!failed(c))
        {
          // Between intact cells nothing; towards a voided cell the node
          // rule's corner regions continue the piece.
          if (n != none && !(element_rule && failed(n)))
            return;
          CellPoints &cp    = cell_points(cell, o[0]);
          const bool  plain = !is_split(c, f[0], f[1])
                             && !is_split(c, f[1], f[2])
                             && !is_split(c, f[2], f[0]);
          if (plain)
          {
            emit(cp.p,
                 {{vertex_pt(cell, cp, f[0]),
                   vertex_pt(cell, cp, f[1]),
                   vertex_pt(cell, cp, f[2])}});
            return;
          }
          // A fan around the face point over the face's boundary, with the
          // split points of the split edges.
          std::vector<unsigned int> ring;
          for (unsigned int i = 0; i < 3; ++i)
          {
            const unsigned int a = f[i], b = f[(i + 1) % 3];
            ring.push_back(vertex_pt(cell, cp, a));
            if (is_split(c, a, b))
              ring.push_back(edge_pt(cell, cp, a, b));
          }
          const unsigned int centre = face_pt(cell, cp, f[0], f[1], f[2]);
          for (std::size_t i = 0; i < ring.size(); ++i)
            emit(cp.p, {{centre, ring[i], ring[(i + 1) % ring.size()]}});
          return;
        }
        for (unsigned int i = 0; i < 3; ++i)
        {
          if (o[f[i]] == none || o[f[i]] == across[i])
            continue;
          const unsigned int a = f[i], b = f[(i + 1) % 3], p = f[(i + 2) % 3];
          CellPoints        &cp = cell_points(cell, o[a]);
          const unsigned int fc = face_pt(cell, cp, f[0], f[1], f[2]);
          const unsigned int va = vertex_pt(cell, cp, a);
          emit(cp.p, {{fc, edge_pt(cell, cp, p, a), va}});
          emit(cp.p, {{fc, va, edge_pt(cell, cp, a, b)}});
        }
      }

      /// Inside a voided cell: between the corner regions of vertices of
      /// different pieces, the quad (edge, face, centre, face) from each
      /// side.
      void
      split_inside(Cell &cell, const std::array<unsigned int, 4> &o)
      {
        const auto &v = cell.v;
        for (unsigned int i = 0; i < 4; ++i)
        {
          if (o[i] == none)
            continue;
          for (unsigned int j = 0; j < 4; ++j)
          {
            if (j == i || o[j] == o[i])
              continue;
            unsigned int l = 0;
            while (l == i || l == j)
              ++l;
            unsigned int q = l + 1;
            while (q == i || q == j)
              ++q;
            CellPoints        &cp = cell_points(cell, o[i]);
            const unsigned int e  = edge_pt(cell, cp, i, j);
            unsigned int       f1 = face_pt(cell, cp, i, j, l);
            unsigned int       f2 = face_pt(cell, cp, i, j, q);
            // Outward from vertex i's region: towards vertex j.
            const auto ref = [&](const std::array<double, 4> &w)
            {
              Vec3 r{};
              for (unsigned int k = 0; k < 4; ++k)
                for (unsigned int d = 0; d < 3; ++d)
                  r[d] += w[k] * X(v[k])[d];
              return r;
            };
            const Vec3 re = ref(cell.edge_w[4 * i + j]),
                       r1 = ref(face_w(cell, i, j, l)),
                       r2 = ref(face_w(cell, i, j, q));
            if (dot(cross(minus(r1, re), minus(r2, re)),
                    minus(X(v[j]), X(v[i])))
                < 0)
              std::swap(f1, f2);
            const unsigned int ct = centre_pt(cell, cp);
            emit(cp.p, {{e, f1, f2}});
            emit(cp.p, {{f1, ct, f2}});
          }
        }
      }

      /// Triangles grouped by piece (a counting sort, stable), and points
      /// grouped by piece too, so that a piece is one stretch of memory for
      /// CGAL and for the files; pieces without any triangle dropped.
      void
      group_by_piece()
      {
        std::vector<unsigned int> count(out.pieces.size() + 1, 0);
        for (const unsigned int p : triangle_piece)
          ++count[p + 1];
        for (std::size_t p = 0; p < out.pieces.size(); ++p)
          count[p + 1] += count[p];
        std::vector<unsigned int> point_count(out.pieces.size() + 1, 0);
        for (const unsigned int p : point_piece)
          ++point_count[p + 1];
        for (std::size_t p = 0; p < out.pieces.size(); ++p)
          point_count[p + 1] += point_count[p];
        std::vector<unsigned int> new_index(point_piece.size());
        {
          std::vector<double> points(out.points.size());
          std::vector<double> damage(out.point_damage.size());
          for (std::size_t i = 0; i < point_piece.size(); ++i)
          {
            const unsigned int j = point_count[point_piece[i]]++;
            new_index[i]         = j;
            damage[j]            = out.point_damage[i];
            for (unsigned int d = 0; d < 3; ++d)
              points[3 * j + d] = out.points[3 * i + d];
          }
          out.points.swap(points);
          out.point_damage.swap(damage);
        }
        out.triangles.resize(triangles.size());
        {
          std::vector<unsigned int> at(count.begin(), count.end() - 1);
          for (std::size_t t = 0; t < triangles.size(); ++t)
            out.triangles[at[triangle_piece[t]]++]
              = {{new_index[triangles[t][0]],
                  new_index[triangles[t][1]],
                  new_index[triangles[t][2]]}};
        }
        std::vector<FragmentSurfaces::Piece> pieces;
        for (unsigned int p = 0; p < out.pieces.size(); ++p)
          if (count[p + 1] > count[p])
          {
            FragmentSurfaces::Piece piece = out.pieces[p];
            piece.first_triangle          = count[p];
            piece.n_triangles             = count[p + 1] - count[p];
            pieces.push_back(piece);
          }
        out.pieces = std::move(pieces);
      }

      const Snapshot                                 &s;
      const TetMesh                                  &mesh;
      const SplitPoints                              &split;
      const std::vector<std::array<unsigned int, 4>> &cells;
      const std::size_t                               n_nodes;
      const std::size_t                               n_cells;
      const bool                                      element_rule;

      FragmentSurfaces          out;
      std::vector<unsigned int> intact_cells_at;
      /// The owner of each node (its corner regions), of each failed cell
      /// (element rule); pieces below n_body_pieces are of the intact mesh.
      std::vector<unsigned int>                owner_of_node, owner_of_cell;
      unsigned int                             n_body_pieces = 0;
      std::vector<std::uint8_t>                split_edge;
      std::vector<std::array<unsigned int, 3>> boundary_faces;
      std::vector<unsigned int>                base_at_node, base_at_edge;

      struct Link
      {
        unsigned int piece, point, next;
      };
      std::size_t first_edge = 0, first_face = 0, first_centre = 0;
      std::vector<unsigned int>                chain_head;
      std::vector<Link>                        links;
      std::vector<unsigned int>                point_piece;
      std::vector<std::array<unsigned int, 3>> triangles;
      std::vector<unsigned int>                triangle_piece;
    };
  } // namespace

  FragmentSurfaces
  split_tetrahedra(const Snapshot    &s,
                   const TetMesh     &mesh,
                   const SplitPoints &split)
  {
    return Splitter(s, mesh, split).run();
  }
} // namespace hyfrac
