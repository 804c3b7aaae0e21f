#include <deal.II/base/utilities.h>
#include <hyfrac/base/parameter_file.h>
#include <hyfrac/surface/surface_parameters.h>

namespace hyfrac
{
  using namespace dealii;

  void
  SurfaceParameters::declare_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Surface reconstruction");
    prm.declare_entry(
      "Split points",
      "midpoint",
      Patterns::Selection("midpoint|damage"),
      "Where the fragment surfaces cut the edges of voided tetrahedra "
      "(hyfrac-surface, doc/surface.md). midpoint: mid-edge, mid-face and "
      "mid-tetrahedron (Nielson and Franck). damage: where the vertex damage, "
      "interpolated along the edge, crosses the damage threshold, fixed when "
      "the first cell with that edge fails.");
    prm.declare_entry("Damage threshold",
                      "0.5",
                      Patterns::Double(0, 1),
                      "The damage at which edges are cut (Split points = "
                      "damage); dimensionless.");
    prm.declare_entry(
      "Simplification length",
      "0",
      Patterns::Double(0),
      "Edges shorter than this fraction of the mean edge of the reference "
      "mesh are collapsed (CGAL edge collapse, sharp edges kept); 0: the "
      "surfaces as split.");
    prm.declare_entry("Feature angle",
                      "60",
                      Patterns::Double(0, 180),
                      "Dihedral angle (degrees) above which an edge is a "
                      "sharp fragment edge that simplification and smoothing "
                      "keep.");
    prm.declare_entry("Smoothing iterations",
                      "0",
                      Patterns::Integer(0),
                      "Iterations of CGAL's angle smoothing with the sharp "
                      "edges held; 0: none.");
    prm.declare_entry("Formats",
                      "vtu",
                      Patterns::MultipleSelection("vtu|ply|obj"),
                      "Files per frame: vtu (surfaces/surface-N.vtu, in the "
                      "series surfaces.pvd, for ParaView), ply (binary, for "
                      "Blender), obj (text, one object per piece, for "
                      "POV-Ray and Blender).");
    prm.declare_entry("First frame",
                      "0",
                      Patterns::Integer(0),
                      "The first snapshot to reconstruct.");
    prm.declare_entry("Last frame",
                      "-1",
                      Patterns::Integer(-1),
                      "The last snapshot to reconstruct; -1: the last one "
                      "written.");
    prm.declare_entry("Number of threads",
                      "0",
                      Patterns::Integer(0),
                      "Frames reconstructed at the same time; 0: one per "
                      "core. The surfaces do not depend on it.");
    prm.leave_subsection();
  }

  void
  SurfaceParameters::parse_parameters(ParameterHandler &prm,
                                      const ParameterFile &)
  {
    prm.enter_subsection("Surface reconstruction");
    split_mode            = prm.get("Split points") == "damage"
                              ? SplitPoints::Mode::damage
                              : SplitPoints::Mode::midpoint;
    damage_threshold      = prm.get_double("Damage threshold");
    simplification_length = prm.get_double("Simplification length");
    feature_angle         = prm.get_double("Feature angle");
    smoothing_iterations  = prm.get_integer("Smoothing iterations");
    const auto formats    = Utilities::split_string_list(prm.get("Formats"));
    const auto has        = [&](const char *f)
    { return std::find(formats.begin(), formats.end(), f) != formats.end(); };
    write_vtu   = has("vtu");
    write_ply   = has("ply");
    write_obj   = has("obj");
    first_frame = prm.get_integer("First frame");
    last_frame  = prm.get_integer("Last frame");
    threads     = prm.get_integer("Number of threads");
    prm.leave_subsection();
  }
} // namespace hyfrac
