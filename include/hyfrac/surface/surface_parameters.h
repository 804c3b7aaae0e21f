#ifndef hyfrac_surface_surface_parameters_h
#define hyfrac_surface_surface_parameters_h

#include <deal.II/base/parameter_handler.h>
#include <hyfrac/surface/tetrahedral_splitting.h>

namespace hyfrac
{
  class ParameterFile;

  /**
   * The "Surface reconstruction" section of a scene: what hyfrac-surface
   * does with the run's snapshots. Declared with the simulation's
   * parameters, so one .prm file describes a scene and its pictures, and
   * hyfrac --print-parameters documents it.
   */
  struct SurfaceParameters
  {
    SplitPoints::Mode split_mode       = SplitPoints::Mode::midpoint;
    double            damage_threshold = 0.5;
    /// Edges shorter than this fraction of the mean reference edge are
    /// collapsed; 0: none.
    double       simplification_length = 0;
    double       feature_angle         = 60; ///< degrees
    unsigned int smoothing_iterations  = 0;
    bool         write_vtu = true, write_ply = false, write_obj = false;
    unsigned int first_frame = 0;
    int          last_frame  = -1; ///< -1: the last snapshot
    unsigned int threads     = 0;  ///< 0: every core

    static void
    declare_parameters(dealii::ParameterHandler &prm);

    void
    parse_parameters(dealii::ParameterHandler &prm, const ParameterFile &file);
  };
} // namespace hyfrac

#endif
