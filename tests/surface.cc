// Fragment surfaces by dynamic tetrahedral splitting (doc/surface.md), on
// hand-built snapshots of a Kuhn mesh of the unit cube (n^3 cubes, six
// tetrahedra each, h = 1 / n):
//
// 1. Split cases of Nielson and Franck from the vertex classes, each case,
//    and on hand-built voided cells whose vertices are particles or belong
//    to intact cells chosen to make each case.
// 2. One particle inside an intact body: two pieces; the particle's surface
//    has 6 triangles per tetrahedron around its node (24 in a Kuhn mesh).
// 3. Random failures (85 % of the cells with the node rule, particles
//    wherever all cells of a node failed; 40 % with the element rule): every
//    piece closed, manifold and outward (CGAL), and in the reference
//    configuration the volumes add up to the mesh volume within 1e-9 (the
//    corner regions tile every voided cell), with midpoint and with
//    damage-driven split points, node and element rule.
// 4. Rigid motion of everything (body, particles and their birth frames):
//    every point moves by the same rotation and translation (round-off).
// 5. Coherence: a second frame with other displacements and no new
//    failures has the same pieces and triangles, index for index.
// 6. Snapshots: a write-read round trip is exact; a truncated file, a
//    missing dataset and a file that is no HDF5 each give a message naming
//    the file.
// 7. A whole run (prm/granite_drop.prm: a granite block dropped on a
//    corner, 5000 tetrahedra, 21 frames) and hyfrac-surface on its
//    snapshots: every piece of every frame closed and manifold, one piece
//    per particle, and the same files with 1 and 2 threads.

#include "tests.h"

#include <cstdio>
#include <filesystem>
#include <hyfrac/base/input_error.h>
#include <hyfrac/output/snapshot.h>
#include <hyfrac/surface/fragment_mesh.h>
#include <hyfrac/surface/reconstruction.h>
#include <limits>
#include <random>

using namespace hyfrac;
using namespace hyfrac_test;

namespace
{
  /// The Kuhn mesh of the unit cube in a snapshot, nothing failed.
  Snapshot
  kuhn_cube(const unsigned int n)
  {
    Snapshot   s;
    const auto node = [n](unsigned int i, unsigned int j, unsigned int k)
    { return (k * (n + 1) + j) * (n + 1) + i; };
    for (unsigned int k = 0; k <= n; ++k)
      for (unsigned int j = 0; j <= n; ++j)
        for (unsigned int i = 0; i <= n; ++i)
        {
          for (const unsigned int c : {i, j, k})
            s.node_reference_position.push_back(double(c) / n);
          s.node_damage.push_back(0);
          s.node_body.push_back(0);
        }
    s.node_position = s.node_reference_position;
    s.node_velocity.assign(s.node_position.size(), 0);
    const unsigned int axes[6][3]
      = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    for (unsigned int k = 0; k < n; ++k)
      for (unsigned int j = 0; j < n; ++j)
        for (unsigned int i = 0; i < n; ++i)
          for (const auto &a : axes)
          {
            unsigned int c[3] = {i, j, k};
            s.cell_nodes.push_back(node(c[0], c[1], c[2]));
            for (unsigned int step = 0; step < 3; ++step)
            {
              ++c[a[step]];
              s.cell_nodes.push_back(node(c[0], c[1], c[2]));
            }
            s.cell_body.push_back(0);
            s.cell_failed.push_back(0);
            s.cell_damage.push_back(0);
          }
    s.conversion_rule = "node";
    return s;
  }

  /// A particle at rest at @p x, born there undeformed (identity frame).
  void
  add_particle(Snapshot &s, const unsigned int origin, const double *x)
  {
    s.particle_origin.push_back(origin);
    s.particle_body.push_back(0);
    for (unsigned int d = 0; d < 3; ++d)
    {
      s.particle_position.push_back(x[d]);
      s.particle_reference_position.push_back(x[d]);
      s.particle_birth_position.push_back(x[d]);
      s.particle_velocity.push_back(0);
    }
    for (unsigned int k = 0; k < 9; ++k)
      s.particle_birth_frame.push_back(k % 4 == 0 ? 1 : 0);
    for (auto *v : {&s.particle_birth_time,
                    &s.particle_mass,
                    &s.particle_volume,
                    &s.particle_radius,
                    &s.particle_pressure,
                    &s.particle_damage})
      v->push_back(0);
  }

  /// Fails @p cells and adds the particles the rule creates, each with the
  /// identity frame (born undeformed).
  void
  fail(Snapshot &s, const std::vector<unsigned int> &cells)
  {
    for (const unsigned int c : cells)
      s.cell_failed[c] = 1;
    const auto add = [&s](const unsigned int origin, const double *x)
    { add_particle(s, origin, x); };
    if (s.conversion_rule == "element")
    {
      for (unsigned int c = 0; c < s.n_cells(); ++c)
        if (s.cell_failed[c])
        {
          double centre[3] = {0, 0, 0};
          for (unsigned int k = 0; k < 4; ++k)
            for (unsigned int d = 0; d < 3; ++d)
              centre[d]
                += 0.25
                   * s.node_reference_position[3 * s.cell_nodes[4 * c + k] + d];
          add(c, centre);
        }
      return;
    }
    std::vector<unsigned int> intact(s.n_nodes(), 0), around(s.n_nodes(), 0);
    for (unsigned int c = 0; c < s.n_cells(); ++c)
      for (unsigned int k = 0; k < 4; ++k)
      {
        ++around[s.cell_nodes[4 * c + k]];
        intact[s.cell_nodes[4 * c + k]] += !s.cell_failed[c];
      }
    for (unsigned int n = 0; n < s.n_nodes(); ++n)
      if (around[n] > 0 && intact[n] == 0)
        add(n, &s.node_reference_position[3 * n]);
  }

  struct Verdict
  {
    bool         all_closed = true, all_manifold = true, all_outward = true;
    bool         particles_manifold = true;
    double       volume             = 0;
    unsigned int pieces = 0, particles = 0;
  };

  Verdict
  judge(const FragmentSurfaces &f)
  {
    const ProcessedSurfaces p = process_fragments(f, SurfaceProcessing());
    Verdict                 v;
    for (unsigned int i = 0; i < p.checks.size(); ++i)
    {
      const PieceCheck &c = p.checks[i];
      v.all_closed        = v.all_closed && c.closed;
      v.all_manifold      = v.all_manifold && c.manifold;
      v.all_outward       = v.all_outward && c.outward;
      v.volume += c.volume;
      if (f.pieces[i].kind == FragmentSurfaces::Piece::Kind::particle)
        v.particles_manifold = v.particles_manifold && c.manifold;
      ++v.pieces;
      v.particles
        += f.pieces[i].kind == FragmentSurfaces::Piece::Kind::particle;
    }
    return v;
  }

  void
  split_cases()
  {
    check_true("case whole", classify({{7, 7, 7, 7}}) == SplitCase::whole);
    check_true("case 3-1", classify({{1, 2, 1, 1}}) == SplitCase::three_one);
    check_true("case 2-2", classify({{1, 2, 2, 1}}) == SplitCase::two_two);
    check_true("case 2-1-1",
               classify({{3, 1, 2, 1}}) == SplitCase::two_one_one);
    check_true("case 1-1-1-1",
               classify({{0, 1, 2, 3}}) == SplitCase::one_one_one_one);

    // Hand-built: a voided cell (0, 1, 2, 3) whose vertices are shared with
    // intact cells, or are particles, chosen for each case.
    const auto voided_cell_case
      = [](const std::vector<std::array<unsigned int, 4>> &intact,
           const std::vector<unsigned int>                &particles)
    {
      Snapshot s;
      s.conversion_rule = "node";
      std::mt19937                           random(1);
      std::uniform_real_distribution<double> u(0, 1);
      for (unsigned int n = 0; n < 12; ++n)
      {
        for (unsigned int d = 0; d < 3; ++d)
          s.node_reference_position.push_back(u(random));
        s.node_damage.push_back(0);
        s.node_body.push_back(0);
      }
      s.node_position = s.node_reference_position;
      s.node_velocity.assign(s.node_position.size(), 0);
      std::vector<std::array<unsigned int, 4>> cells = {{{0, 1, 2, 3}}};
      cells.insert(cells.end(), intact.begin(), intact.end());
      for (unsigned int c = 0; c < cells.size(); ++c)
      {
        s.cell_nodes.insert(s.cell_nodes.end(),
                            cells[c].begin(),
                            cells[c].end());
        s.cell_body.push_back(0);
        s.cell_failed.push_back(c == 0);
        s.cell_damage.push_back(0);
      }
      for (const unsigned int n : particles)
        add_particle(s, n, &s.node_reference_position[3 * n]);
      const TetMesh mesh(s);
      SplitPoints   split;
      split.record(s, mesh);
      const auto cases = split_tetrahedra(s, mesh, split).split_cases;
      for (unsigned int k = 0; k < 5; ++k)
        if (cases[k] == 1)
          return k;
      return 5u;
    };
    // All four in one piece (two intact cells joined at node 4).
    check_true("hand-built: whole",
               voided_cell_case({{{0, 1, 2, 4}}, {{3, 4, 5, 6}}}, {}) == 0);
    // Face 1 2 3 on an intact cell, node 0 a particle.
    check_true("hand-built: 3-1", voided_cell_case({{{1, 2, 3, 4}}}, {0}) == 1);
    // Edge 0 1 on one intact cell, edge 2 3 on another.
    check_true("hand-built: 2-2",
               voided_cell_case({{{0, 1, 4, 5}}, {{2, 3, 6, 7}}}, {}) == 2);
    // Edge 0 1 on an intact cell, nodes 2 and 3 particles.
    check_true("hand-built: 2-1-1",
               voided_cell_case({{{0, 1, 4, 5}}}, {2, 3}) == 3);
    // Four particles.
    check_true("hand-built: 1-1-1-1", voided_cell_case({}, {0, 1, 2, 3}) == 4);

    // The Kuhn cube (n = 1) with every cell failed: eight particles, every
    // cell 1-1-1-1; the corner regions of each particle make its piece.
    Snapshot s = kuhn_cube(1);
    fail(s, {0, 1, 2, 3, 4, 5});
    const TetMesh mesh(s);
    SplitPoints   split;
    split.record(s, mesh);
    const FragmentSurfaces f = split_tetrahedra(s, mesh, split);
    check_true("whole cube voided: every cell 1-1-1-1",
               f.split_cases[4] == 6 && f.split_cases[0] == 0);
    const Verdict v = judge(f);
    check_true("whole cube voided: 8 particles, closed, manifold, outward",
               v.particles == 8 && v.pieces == 8 && v.all_closed
                 && v.all_manifold && v.all_outward);
    check("whole cube voided: volume of the pieces", v.volume, 1, 1e-12);
  }

  void
  one_particle()
  {
    Snapshot s = kuhn_cube(4);
    // Every cell around the centre node (2, 2, 2) = node 62.
    std::vector<unsigned int> around;
    for (unsigned int c = 0; c < s.n_cells(); ++c)
      for (unsigned int k = 0; k < 4; ++k)
        if (s.cell_nodes[4 * c + k] == 62)
          around.push_back(c);
    fail(s, around);
    const TetMesh mesh(s);
    SplitPoints   split;
    split.record(s, mesh);
    const FragmentSurfaces f = split_tetrahedra(s, mesh, split);
    const Verdict          v = judge(f);
    check_true("one particle: a body and a particle",
               v.pieces == 2 && v.particles == 1);
    check_true("one particle: closed, manifold, outward",
               v.all_closed && v.all_manifold && v.all_outward);
    unsigned int particle_triangles = 0;
    for (const auto &p : f.pieces)
      if (p.kind == FragmentSurfaces::Piece::Kind::particle)
        particle_triangles = p.n_triangles;
    std::cout << "cells around the node: " << around.size() << std::endl;
    check("one particle: triangles (6 per cell around it)",
          particle_triangles,
          6 * around.size(),
          0);
    check("one particle: volumes add up to the cube", v.volume, 1, 1e-9);
    // The 3-1 cases: every voided cell has one particle vertex and three of
    // the body.
    check_true("one particle: every voided cell is 3-1",
               f.split_cases[1] == around.size());
  }

  Snapshot
  random_failures(const unsigned int n,
                  const double       fraction,
                  const unsigned int seed,
                  const std::string &rule)
  {
    Snapshot s        = kuhn_cube(n);
    s.conversion_rule = rule;
    std::mt19937                           random(seed);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<unsigned int>              cells;
    for (unsigned int c = 0; c < s.n_cells(); ++c)
      if (u(random) < fraction)
        cells.push_back(c);
    for (unsigned int i = 0; i < s.n_nodes(); ++i)
      s.node_damage[i] = u(random);
    fail(s, cells);
    return s;
  }

  void
  random_tiling()
  {
    for (const std::string rule : {"node", "element"})
      for (const auto mode :
           {SplitPoints::Mode::midpoint, SplitPoints::Mode::damage})
      {
        const std::string name
          = rule + " rule, "
            + (mode == SplitPoints::Mode::midpoint ? "midpoint" : "damage")
            + " split";
        // Enough failures for many particles under either rule.
        const Snapshot s
          = random_failures(5, rule == "node" ? 0.85 : 0.4, 7, rule);
        const TetMesh mesh(s);
        SplitPoints   split(mode, 0.5);
        split.record(s, mesh);
        const FragmentSurfaces f = split_tetrahedra(s, mesh, split);
        const Verdict          v = judge(f);
        std::cout << name << ": " << v.pieces << " pieces, " << v.particles
                  << " particles, " << f.triangles.size() << " triangles"
                  << std::endl;
        // The element rule leaves intact cells that touch by an edge only:
        // its body pieces need not be 2-manifolds, its particles are.
        check_true(name + ": every piece closed and outward, "
                     + (rule == "node" ? "all" : "particles") + " manifold",
                   v.all_closed && v.all_outward && v.particles > 10
                     && (rule == "node" ? v.all_manifold
                                        : v.particles_manifold));
        check(name + ": volumes add up to the mesh", v.volume, 1, 1e-9);
      }
  }

  void
  rigid_motion_and_coherence()
  {
    const Snapshot s = random_failures(4, 0.8, 11, "node");
    const TetMesh  mesh(s);
    SplitPoints    split;
    split.record(s, mesh);
    const FragmentSurfaces f = split_tetrahedra(s, mesh, split);

    // Rotation about (1, 2, 3) by 0.7 rad, then a shift.
    const double c = std::cos(0.7), sn = std::sin(0.7), l = std::sqrt(14.0);
    const double a[3] = {1 / l, 2 / l, 3 / l};
    double       r[9];
    for (unsigned int i = 0; i < 3; ++i)
      for (unsigned int j = 0; j < 3; ++j)
        r[3 * i + j] = (i == j ? c : 0) + (1 - c) * a[i] * a[j];
    r[1] -= sn * a[2];
    r[2] += sn * a[1];
    r[3] += sn * a[2];
    r[5] -= sn * a[0];
    r[6] -= sn * a[1];
    r[7] += sn * a[0];
    const double shift[3] = {3, -2, 5};
    const auto   move     = [&](std::vector<double> &points)
    {
      for (std::size_t p = 0; p < points.size() / 3; ++p)
      {
        const double x[3]
          = {points[3 * p], points[3 * p + 1], points[3 * p + 2]};
        for (unsigned int i = 0; i < 3; ++i)
          points[3 * p + i] = r[3 * i] * x[0] + r[3 * i + 1] * x[1]
                              + r[3 * i + 2] * x[2] + shift[i];
      }
    };
    Snapshot moved = s;
    move(moved.node_position);
    move(moved.particle_position);
    for (std::size_t p = 0; p < moved.n_particles(); ++p)
      for (unsigned int k = 0; k < 9; ++k)
        moved.particle_birth_frame[9 * p + k] = r[k];
    const FragmentSurfaces g        = split_tetrahedra(moved, mesh, split);
    std::vector<double>    expected = f.points;
    move(expected);
    double deviation = 0;
    for (std::size_t i = 0; i < expected.size(); ++i)
      deviation = std::max(deviation, std::abs(expected[i] - g.points[i]));
    check_true("rigid motion: same triangles", g.triangles == f.triangles);
    check("rigid motion: largest deviation of a point", deviation, 0, 1e-12);

    // Another frame, no new failures: random displacements of the nodes.
    Snapshot                               later = s;
    std::mt19937                           random(3);
    std::uniform_real_distribution<double> u(-0.05, 0.05);
    for (double &x : later.node_position)
      x += u(random);
    for (double &x : later.particle_position)
      x += u(random);
    const FragmentSurfaces h           = split_tetrahedra(later, mesh, split);
    bool                   same_pieces = h.pieces.size() == f.pieces.size();
    for (unsigned int p = 0; same_pieces && p < f.pieces.size(); ++p)
      same_pieces = h.pieces[p].n_triangles == f.pieces[p].n_triangles
                    && h.pieces[p].origin == f.pieces[p].origin;
    check_true("coherence: same pieces, same triangle counts", same_pieces);
    check_true("coherence: same triangles", h.triangles == f.triangles);
    unsigned int n_particles = 0, particle_triangles = 0;
    for (const auto &p : f.pieces)
      if (p.kind == FragmentSurfaces::Piece::Kind::particle)
      {
        ++n_particles;
        particle_triangles += p.n_triangles;
      }
    std::cout << "triangles per particle before simplification: "
              << double(particle_triangles) / n_particles << std::endl;

    // Simplification and smoothing keep every piece closed and manifold.
    SurfaceProcessing processing;
    processing.simplification_length = 0.1;
    processing.smoothing_iterations  = 2;
    const ProcessedSurfaces p        = process_fragments(h, processing);
    bool                    fine     = true;
    for (const PieceCheck &c : p.checks)
      fine = fine && c.closed && c.manifold;
    std::cout << "simplified: " << p.triangles_before << " -> "
              << p.triangles_after << " triangles" << std::endl;
    check_true("simplified and smoothed: every piece closed and manifold",
               fine && p.triangles_after < p.triangles_before);
  }

  void
  snapshot_files()
  {
    const Snapshot s = random_failures(2, 0.5, 5, "node");
    s.write("snapshot-00000.h5");
    const Snapshot r = Snapshot::read("snapshot-00000.h5");
    check_true("snapshot round trip",
               r.node_position == s.node_position
                 && r.cell_nodes == s.cell_nodes
                 && r.cell_failed == s.cell_failed
                 && r.particle_birth_frame == s.particle_birth_frame
                 && r.particle_origin == s.particle_origin
                 && r.conversion_rule == s.conversion_rule
                 && !std::filesystem::exists("snapshot-00000.h5.part"));
    const auto message = [](const std::string &file)
    {
      try
      {
        Snapshot::read(file);
      }
      catch (const InputError &e)
      {
        return std::string(e.what());
      }
      return std::string("no error");
    };
    {
      std::filesystem::copy_file(
        "snapshot-00000.h5",
        "truncated.h5",
        std::filesystem::copy_options::overwrite_existing);
      std::filesystem::resize_file("truncated.h5",
                                   std::filesystem::file_size("truncated.h5")
                                     / 2);
      const std::string m = message("truncated.h5");
      std::cout << m << std::endl;
      check_true("truncated snapshot: named in the message",
                 m.rfind("truncated.h5: ", 0) == 0);
    }
    {
      Snapshot broken = s;
      broken.cell_body.pop_back();
      broken.write("short.h5");
      const std::string m = message("short.h5");
      std::cout << m << std::endl;
      check_true("inconsistent snapshot: names the file and the dataset",
                 m.find("short.h5: dataset /cells/nodes should have") == 0);
    }
    {
      Snapshot broken         = s;
      broken.node_position[7] = std::numeric_limits<double>::quiet_NaN();
      broken.write("nan.h5");
      const std::string m = message("nan.h5");
      std::cout << m << std::endl;
      check_true("a value not finite: names the file, dataset and row",
                 m
                   == "nan.h5: dataset /nodes/position holds a value that is "
                      "not finite (row 2)");
    }
    {
      std::ofstream("not_hdf5.h5") << "hello";
      check_true("not an HDF5 file",
                 message("not_hdf5.h5") == "not_hdf5.h5: not an HDF5 file");
      check_true("missing snapshot",
                 message("nowhere.h5") == "nowhere.h5: no such snapshot file");
    }
  }
  std::string
  file_contents(const std::string &name)
  {
    std::ifstream      in(name, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }

  void
  whole_run()
  {
    // The scene as shipped, its output here ("output" is the test's log).
    const std::string directory = "granite_run";
    {
      std::string prm
        = file_contents(HYFRAC_SOURCE_DIR "/prm/granite_drop.prm");
      const std::string entry = "set Directory = output/granite_drop";
      prm.replace(prm.find(entry),
                  entry.size(),
                  "set Directory = " + directory);
      Simulator simulator(write_prm("granite_run", prm));
      simulator.run();
    }
    SurfaceParameters parameters;
    parameters.split_mode            = SplitPoints::Mode::damage;
    parameters.simplification_length = 0.2;
    parameters.threads               = 1;
    const auto        one = Reconstruction(directory, parameters).run();
    const std::string last
      = file_contents(directory + "/surfaces/surface-00020.vtu");
    parameters.threads = 2;
    const auto two     = Reconstruction(directory, parameters).run();
    check_true(
      "whole run: same surfaces with 1 and 2 threads",
      !last.empty()
        && last == file_contents(directory + "/surfaces/surface-00020.vtu"));

    bool         closed = true, one_piece_per_particle = true;
    unsigned int particles = 0, triangles = 0;
    for (const auto &frame : one)
    {
      closed = closed && frame.not_closed == 0 && frame.not_manifold == 0;
      const Snapshot s = Snapshot::read(
        directory + "/snapshots/snapshot-"
        + std::string(5 - std::to_string(frame.frame).size(), '0')
        + std::to_string(frame.frame) + ".h5");
      one_piece_per_particle
        = one_piece_per_particle && frame.particles == s.n_particles();
      particles = frame.particles;
      triangles = frame.triangles_split;
    }
    std::cout << one.size() << " frames; last: " << one.back().particles
              << " particles, " << one.back().body_pieces << " body pieces, "
              << one.back().triangles_split << " -> "
              << one.back().triangles_simplified << " triangles, split cases "
              << one.back().split_cases[0] << ',' << one.back().split_cases[1]
              << ',' << one.back().split_cases[2] << ','
              << one.back().split_cases[3] << ',' << one.back().split_cases[4]
              << std::endl;
    check_true("whole run: 21 frames, particles at the end",
               one.size() == 21 && particles > 50 && triangles > 0);
    check_true("whole run: every piece of every frame closed and manifold",
               closed);
    check_true("whole run: one piece per particle", one_piece_per_particle);
    check_true("whole run: series and log written",
               std::filesystem::exists(directory + "/surfaces.pvd")
                 && std::filesystem::exists(directory + "/surfaces/log.txt"));

    const auto message
      = [](const std::string &where, const SurfaceParameters &p)
    {
      try
      {
        Reconstruction(where, p).run();
      }
      catch (const InputError &e)
      {
        return std::string(e.what());
      }
      return std::string("no error");
    };
    check_true("no snapshots: named",
               message("nothing", parameters)
                 == "nothing/snapshots: no snapshots (run the scene "
                    "with Output/Write snapshots = true)");
    SurfaceParameters beyond = parameters;
    beyond.first_frame       = 30;
    const std::string m      = message(directory, beyond);
    std::cout << m << std::endl;
    check_true("frames that do not exist: named",
               m.rfind("Surface reconstruction: frames 30 to 20 asked for", 0)
                 == 0);
    std::ofstream(directory + "/snapshots/snapshot-00021.h5") << "broken";
    const std::string b = message(directory, parameters);
    std::cout << b << std::endl;
    check_true("broken snapshot: named",
               b
                 == directory
                      + "/snapshots/snapshot-00021.h5: not an HDF5 "
                        "file");
    std::filesystem::remove(directory + "/snapshots/snapshot-00021.h5");
  }
} // namespace

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  split_cases();
  one_particle();
  random_tiling();
  rigid_motion_and_coherence();
  snapshot_files();
  whole_run();
}
