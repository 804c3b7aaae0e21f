#include <deal.II/base/exceptions.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_in.h>
#include <deal.II/grid/tria.h>
#include <filesystem>
#include <fstream>
#include <hyfrac/base/input_error.h>
#include <hyfrac/base/run_program.h>
#include <hyfrac/mesh/body.h>
#include <hyfrac/mesh/body_mesh.h>
#include <hyfrac/mesh/mesh_checks.h>
#include <hyfrac/mesh/msh_file.h>
#include <sstream>

namespace hyfrac
{
  using namespace dealii;

  double
  signed_volume(const Point<3> &a,
                const Point<3> &b,
                const Point<3> &c,
                const Point<3> &d)
  {
    return scalar_product(b - a, cross_product_3d(c - a, d - a)) / 6.0;
  }

  double
  tetrahedron_quality(const Point<3> &a,
                      const Point<3> &b,
                      const Point<3> &c,
                      const Point<3> &d)
  {
    const std::array<const Point<3> *, 4> x{{&a, &b, &c, &d}};
    double                                longest = 0;
    for (unsigned int i = 0; i < 4; ++i)
      for (unsigned int j = i + 1; j < 4; ++j)
        longest = std::max(longest, x[i]->distance(*x[j]));
    return 6 * std::sqrt(2.0) * signed_volume(a, b, c, d)
           / std::pow(longest, 3);
  }

  namespace
  {
    // Meshes a .geo file with gmsh into the scratch directory; gmsh's own
    // messages go to a log file next to the mesh so a failure can be read.
    // Paths as absolute ones: a name that starts with '-' is not an option.
    std::string
    mesh_geo_file(const BodyParameters &body, const std::string &scratch)
    {
      std::filesystem::create_directories(scratch);
      const std::string msh
        = std::filesystem::absolute(scratch + "/" + body.name + ".msh");
      const std::string log = scratch + "/" + body.name + ".gmsh.log";
      std::filesystem::remove(msh);
      const int status = run_program({"gmsh",
                                      "-3",
                                      "-format",
                                      "msh41",
                                      "-o",
                                      msh,
                                      std::filesystem::absolute(body.mesh)},
                                     log);
      if (status != 0 || !std::filesystem::is_regular_file(msh))
        throw InputError(body.mesh + ": gmsh could not mesh this file (exit "
                         + std::to_string(status) + ", see " + log + ")");
      return msh;
    }

    void
    read_gmsh_file(const std::string &file_name, Triangulation<3> &tria)
    {
      std::ifstream in(file_name);
      if (!in)
        throw InputError(file_name + ": cannot open the mesh file");
      GridIn<3> grid_in;
      grid_in.attach_triangulation(tria);
      try
      {
        grid_in.read_msh(in);
      }
      catch (const ExceptionBase &e)
      {
        std::ostringstream info;
        e.print_info(info);
        throw InputError(file_name
                         + ": cannot read the mesh: " + one_line(info.str()));
      }
      catch (const std::exception &e)
      {
        throw InputError(file_name
                         + ": cannot read the mesh: " + one_line(e.what()));
      }
      if (tria.n_active_cells() == 0)
        throw InputError(file_name + ": the mesh has no cells");
      for (const auto &cell : tria.active_cell_iterators())
        if (!cell->reference_cell().is_simplex())
          throw InputError(file_name
                           + ": the mesh has cells that are not tetrahedra");
    }

    void
    make_tria(const BodyParameters &body,
              const std::string    &scratch,
              Triangulation<3>     &tria)
    {
      if (body.mesh == "box")
      {
        GridGenerator::subdivided_hyper_rectangle_with_simplices(
          tria,
          {body.box_subdivisions[0],
           body.box_subdivisions[1],
           body.box_subdivisions[2]},
          body.box_lower,
          body.box_upper);
        // deal.II 9.4 cannot colorize this mesh: the ids 2 d and 2 d + 1
        // of the lower and upper faces in direction d are set here.
        for (const auto &cell : tria.active_cell_iterators())
          for (const auto &face : cell->face_iterators())
            if (face->at_boundary())
              for (unsigned int d = 0; d < 3; ++d)
              {
                const double tolerance
                  = 1e-9 * (body.box_upper[d] - body.box_lower[d]);
                if (std::abs(face->center()[d] - body.box_lower[d]) < tolerance)
                  face->set_boundary_id(2 * d);
                else if (std::abs(face->center()[d] - body.box_upper[d])
                         < tolerance)
                  face->set_boundary_id(2 * d + 1);
              }
      }
      else if (body.mesh == "cylinder" || body.mesh == "sphere")
      {
        Triangulation<3> hexes;
        if (body.mesh == "cylinder")
          GridGenerator::cylinder(hexes, body.radius, body.length / 2);
        else
          GridGenerator::hyper_ball(hexes, Point<3>(), body.radius);
        hexes.refine_global(body.refinements);
        GridGenerator::convert_hypercube_to_simplex_mesh(hexes, tria);
      }
      else
      {
        const std::string msh
          = std::filesystem::path(body.mesh).extension() == ".geo"
              ? mesh_geo_file(body, scratch)
              : body.mesh;
        check_msh_file(msh, body.name);
        read_gmsh_file(msh, tria);
      }
    }
    /**
     * Puts the cells of @p mesh in the order of a Morton (Z-order) curve
     * through their centroids and numbers the vertices in the order the
     * cells first use them: neighbours in space become neighbours in
     * memory. A mesher's own order can be far from that (gmsh's HXT is):
     * the element loop would gather its nodes from all over memory.
     */
    void
    order_for_locality(BodyMesh &mesh)
    {
      Point<3> lower = mesh.vertices[0], upper = mesh.vertices[0];
      for (const auto &p : mesh.vertices)
        for (unsigned int d = 0; d < 3; ++d)
        {
          lower[d] = std::min(lower[d], p[d]);
          upper[d] = std::max(upper[d], p[d]);
        }
      const auto key = [&](const std::array<unsigned int, 4> &cell)
      {
        std::uint64_t code = 0;
        for (unsigned int d = 0; d < 3; ++d)
        {
          double centre = 0;
          for (const unsigned int v : cell)
            centre += mesh.vertices[v][d] / 4;
          const double extent = upper[d] - lower[d];
          const auto   q      = static_cast<std::uint64_t>(
            extent > 0 ? std::clamp((centre - lower[d]) / extent, 0.0, 1.0)
                           * ((1 << 21) - 1)
                              : 0.0);
          for (unsigned int b = 0; b < 21; ++b)
            code |= ((q >> b) & 1) << (3 * b + d);
        }
        return code;
      };
      std::vector<std::pair<std::uint64_t, unsigned int>> order;
      for (unsigned int c = 0; c < mesh.cells.size(); ++c)
        order.emplace_back(key(mesh.cells[c]), c);
      std::sort(order.begin(), order.end());

      std::vector<unsigned int>                renumber(mesh.vertices.size(),
                                         numbers::invalid_unsigned_int);
      std::vector<std::array<unsigned int, 4>> cells;
      unsigned int                             next = 0;
      for (const auto &entry : order)
      {
        auto cell = mesh.cells[entry.second];
        for (unsigned int &v : cell)
        {
          if (renumber[v] == numbers::invalid_unsigned_int)
            renumber[v] = next++;
          v = renumber[v];
        }
        cells.push_back(cell);
      }
      BodyMesh ordered;
      ordered.cells = std::move(cells);
      ordered.vertices.resize(next);
      ordered.vertex_boundary_ids.resize(next);
      ordered.vertex_on_boundary.resize(next);
      for (unsigned int v = 0; v < mesh.vertices.size(); ++v)
        if (renumber[v] != numbers::invalid_unsigned_int)
        {
          ordered.vertices[renumber[v]] = mesh.vertices[v];
          ordered.vertex_boundary_ids[renumber[v]]
            = mesh.vertex_boundary_ids[v];
          ordered.vertex_on_boundary[renumber[v]] = mesh.vertex_on_boundary[v];
        }
      mesh = std::move(ordered);
    }
  } // namespace

  BodyMesh
  make_body_mesh(const BodyParameters &body, const std::string &scratch)
  {
    Triangulation<3> tria;
    make_tria(body, scratch, tria);

    // Rodrigues' rotation about the normalised axis.
    const Tensor<1, 3> k     = body.rotation_axis / body.rotation_axis.norm();
    const double       c     = std::cos(body.rotation_angle);
    const double       s     = std::sin(body.rotation_angle);
    const auto         place = [&](const Point<3> &p0)
    {
      const Tensor<1, 3> p = body.mesh_scale * p0;
      const Tensor<1, 3> r
        = c * p + s * cross_product_3d(k, p) + (1 - c) * (k * p) * k;
      return Point<3>(r + body.translation);
    };

    BodyMesh                  mesh;
    std::vector<unsigned int> new_index(tria.n_vertices(),
                                        numbers::invalid_unsigned_int);
    const auto               &used = tria.get_used_vertices();
    for (unsigned int v = 0; v < tria.n_vertices(); ++v)
      if (used[v])
      {
        new_index[v] = mesh.vertices.size();
        mesh.vertices.push_back(place(tria.get_vertices()[v]));
      }
    mesh.vertex_boundary_ids.assign(mesh.vertices.size(), 0);
    mesh.vertex_on_boundary.assign(mesh.vertices.size(), false);

    unsigned int element = 0;
    for (const auto &cell : tria.active_cell_iterators())
    {
      std::array<unsigned int, 4> vertices;
      for (unsigned int v = 0; v < 4; ++v)
        vertices[v] = new_index[cell->vertex_index(v)];
      const auto        &x       = mesh.vertices;
      const double       volume  = signed_volume(x[vertices[0]],
                                          x[vertices[1]],
                                          x[vertices[2]],
                                          x[vertices[3]]);
      const double       quality = tetrahedron_quality(x[vertices[0]],
                                                 x[vertices[1]],
                                                 x[vertices[2]],
                                                 x[vertices[3]]);
      std::ostringstream where;
      where << "body '" << body.name << "' (" << body.mesh << "): element "
            << element;
      if (quality < -1e-6)
        throw InputError(where.str() + " is inverted (signed volume "
                         + std::to_string(volume) + " m^3)");
      if (!(quality > 1e-6))
      {
        where << " is degenerate (quality " << quality
              << ", 1 for a regular tetrahedron)";
        throw InputError(where.str());
      }
      mesh.cells.push_back(vertices);

      for (unsigned int f = 0; f < 4; ++f)
        if (cell->face(f)->at_boundary())
        {
          const auto id = cell->face(f)->boundary_id();
          for (unsigned int v = 0; v < 3; ++v)
          {
            const unsigned int i = new_index[cell->face(f)->vertex_index(v)];
            mesh.vertex_on_boundary[i] = true;
            if (id < 64)
              mesh.vertex_boundary_ids[i] |= std::uint64_t(1) << id;
          }
        }
      ++element;
    }
    const MeshSummary summary = check_body_mesh(body, mesh);
    // Generated meshes come in a structured order already; a mesh file's
    // is the mesher's (errors above name the element as in the file).
    if (body.is_mesh_file() && body.order_for_locality)
      order_for_locality(mesh);
    mesh.summary = summary;
    return mesh;
  }
} // namespace hyfrac
