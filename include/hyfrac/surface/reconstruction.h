#ifndef hyfrac_surface_reconstruction_h
#define hyfrac_surface_reconstruction_h

#include <array>
#include <hyfrac/surface/surface_parameters.h>
#include <string>
#include <vector>

namespace hyfrac
{
  /**
   * hyfrac-surface: the fragment surfaces of a run, frame by frame, from its
   * snapshots ("<output directory>/snapshots"), into
   * "<output directory>/surfaces/" (surface-N.vtu, .ply, .obj as asked),
   * the ParaView series "<output directory>/surfaces.pvd" and a log
   * "surfaces/log.txt" with one line per frame: pieces, particles,
   * triangles before and after simplification, split cases, pieces that
   * are not closed or not manifold, and the time taken.
   *
   * Frames are independent once the split points are fixed (with
   * damage-driven split points a first pass reads the failures of every
   * frame up to the last one in order), so they are reconstructed in
   * parallel; the result does not depend on the number of threads.
   */
  class Reconstruction
  {
  public:
    struct FrameSummary
    {
      unsigned int frame;
      double       time;
      unsigned int body_pieces          = 0;
      unsigned int particles            = 0;
      std::size_t  triangles_split      = 0;
      std::size_t  triangles_simplified = 0;
      /// Of the particles' pieces, before simplification.
      std::size_t                 particle_triangles = 0;
      std::array<unsigned int, 5> split_cases{};
      unsigned int                not_closed      = 0;
      unsigned int                not_manifold    = 0;
      double                      volume          = 0; ///< enclosed, m^3
      double                      seconds_split   = 0;
      double                      seconds_process = 0;
      double                      seconds_total   = 0;
    };

    Reconstruction(const std::string       &output_directory,
                   const SurfaceParameters &parameters);

    /// Reconstructs the frames asked for; returns their summaries in frame
    /// order. Throws InputError for a broken snapshot (naming the file), a
    /// frame range that does not exist or holds no snapshot. Snapshots
    /// missing within the range (or before it, where the split points
    /// need every frame) are skipped, each gap named in warnings().
    std::vector<FrameSummary>
    run();

    /// What run() found worth saying but not an error, one line each.
    const std::vector<std::string> &
    warnings() const
    {
      return notes;
    }

  private:
    /// The gaps in the snapshots' numbers from @p from to @p to, as
    /// warnings.
    void
    note_gaps(const std::vector<std::pair<unsigned long, std::string>> &files,
              const unsigned int                                        from,
              const unsigned int                                        to);

    std::string              directory;
    SurfaceParameters        parameters;
    std::vector<std::string> notes;
  };
} // namespace hyfrac

#endif
