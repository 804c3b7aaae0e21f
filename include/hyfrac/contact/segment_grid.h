#ifndef hyfrac_contact_segment_grid_h
#define hyfrac_contact_segment_grid_h

#include <deal.II/base/types.h>
#include <hyfrac/base/lanes.h>
#include <hyfrac/base/parallel_chunks.h>
#include <hyfrac/base/uninitialized_vector.h>
#include <hyfrac/contact/boundary_surface.h>
#include <hyfrac/contact/segment_geometry.h>
#include <string>
#include <vector>

namespace hyfrac
{
  class CheckpointWriter;
  class CheckpointReader;

  /// A segment's frame at a build or patch: its plane (its first vertex
  /// a, by its node, and the unit normal, zero for a degenerate triangle
  /// or an empty slot), the dual vectors giving the barycentric weights
  /// of its other two vertices, w = d . (p - a), and its body; one
  /// record, as a query reads them together. The vertex is named by its
  /// node, not stored as a position: the grid's memory is fresh at the first
  /// build, and its page faults are that build's main cost.
  struct SegmentFrame
  {
    double       normal[3];
    double       b[3];
    double       c[3];
    unsigned int vertex;
    unsigned int body;
  };

  /// The frame of slot @p s at positions @p x (@p element_body: each
  /// local element's body).
  inline void
  segment_frame(const double                    *x,
                const BoundarySurface           &surface,
                const std::vector<unsigned int> &element_body,
                const unsigned int               s,
                SegmentFrame                    &g)
  {
    if (!surface.alive(s))
    {
      // No plane: never a candidate, never a normal.
      g      = SegmentFrame{};
      g.body = dealii::numbers::invalid_unsigned_int;
      return;
    }
    const auto   &segment = surface.segments()[s];
    const auto   &nodes   = segment.nodes;
    const double *a = x + 3 * nodes[0], *b = x + 3 * nodes[1],
                 *c = x + 3 * nodes[2];
    g.vertex        = nodes[0];
    segment_geometry::plane_and_duals(a, b, c, g.normal, g.b, g.c);
    g.body = element_body[segment.element];
  }

  /// A uniform grid (bucket sort) of segments by their centres, each with
  /// its search sphere (centre and radius) and its frame stored beside it
  /// in cell order:
  /// a point looks at the cells within the largest radius and tests the
  /// spheres there, reading memory in sequence. The cells are half the
  /// largest radius wide, so a query tests the segments of a box 2.5 to 3
  /// radii wide (binning each segment into every cell its sphere touches
  /// would make it test a box 4 radii wide). Segments of very different sizes
  /// (a coarse body beside a fine one) go to levels of radii within a factor of
  /// two, each a grid of its own, so that a few large segments do not make
  /// every query scan the cells of their radius.
  class SegmentGrid
  {
  public:
    SegmentGrid() = default;

    /// The grid into a checkpoint, and back (the frames are made again
    /// before any query).
    void
    save(CheckpointWriter &out) const;
    void
    load(CheckpointReader &in);

    /// A segment's search radius sqrt(2) R + margin from its size R (per
    /// slot); with @p own, its own reach sqrt(2) R is kept too, for a query
    /// of its own margin. Worked out where they are read rather than stored
    /// per slot, which would be fresh memory at the first build.
    struct Radii
    {
      const double *size;
      double        margin;
      bool          own;

      double
      own_reach(const unsigned int s) const
      {
        return std::sqrt(2.0) * size[s];
      }
      double
      search(const unsigned int s) const
      {
        return std::sqrt(2.0) * size[s] + margin;
      }
    };

    /// The segments @p members with their centres (3 per slot) and
    /// @p radii. Their frames are set by update_frames().
    SegmentGrid(const std::vector<unsigned int> &members,
                const double                    *centre,
                const Radii                     &radii);

    /// Each entry's frame from @p fill(s, frame) for its segment s, on all
    /// threads: the queries read a segment's frame next to its sphere, in
    /// cell order, in sequence (not a frame per slot, read at random and a
    /// second copy of every plane).
    template <typename Fill>
    void
    update_frames(const Fill &fill)
    {
      for (Level &level : levels)
      {
        level.frames.resize(level.entries.size());
        chunks::for_each_index(
          level.entries.size(),
          [&](const std::size_t e) { fill(level.entries[e], level.frames[e]); },
          1024);
      }
    }

    /// Calls @p f(s, frame) for the segments s whose search sphere holds
    /// @p p, in an order that depends on the grid only (frame: the
    /// segment's at the last update_frames()). With a
    /// @p margin (>= 0) and own reaches kept, the sphere is the segment's own
    /// reach plus the margin instead, a part in 1e12 wider (the caller's own
    /// test of that radius decides): the full build's query, whose margin
    /// is less than the grid's, tests a smaller box.
    template <typename Function>
    void
    for_each(const double *p, const Function &f, const double margin = -1) const
    {
      for (const Level &level : levels)
        level.for_each(p, f, margin);
    }

  private:
    struct Level
    {
      Level() = default;

      Level(const std::vector<unsigned int> &members,
            const double                    *centre,
            const Radii                     &radii);

      void
      save(CheckpointWriter &out, const std::string &prefix) const;
      void
      load(CheckpointReader &in, const std::string &prefix);

      template <typename Function>
      void
      for_each(const double *p, const Function &f, const double margin) const
      {
        using L                      = lanes::Lanes;
        constexpr unsigned int W     = lanes::n_lanes;
        const bool             own   = margin >= 0 && !reaches.empty();
        const double           reach = own ? largest_reach + margin : radius;
        std::size_t            from[3], to[3];
        for (unsigned int d = 0; d < 3; ++d)
        {
          if (!(p[d] >= lower[d] - reach && p[d] <= upper[d] + reach))
            return;
          from[d] = coordinate(p[d] - reach, d);
          to[d]   = coordinate(p[d] + reach, d);
        }
        const L point[3] = {lanes::splat<L>(p[0]),
                            lanes::splat<L>(p[1]),
                            lanes::splat<L>(p[2])};
        const L widen    = lanes::splat<L>(margin * (1 + 1e-12));
        // A row's cells hold consecutive entries: four spheres at a time,
        // one branch per four (a branch per entry mispredicts often: about
        // a quarter of the spheres hold the point), the lanes past the
        // row's end masked off.
        for (std::size_t k = from[2]; k <= to[2]; ++k)
          for (std::size_t j = from[1]; j <= to[1]; ++j)
          {
            const std::size_t  row   = dims[0] * (j + dims[1] * k);
            const unsigned int begin = cell_start[row + from[0]];
            const unsigned int end   = cell_start[row + to[0] + 1];
            for (unsigned int e = begin; e < end; e += W)
            {
              L sphere[4];
              lanes::transpose_load(&spheres[4 * e],
                                    &spheres[4 * e + 4],
                                    &spheres[4 * e + 8],
                                    &spheres[4 * e + 12],
                                    sphere);
              L distance2 = lanes::splat<L>(0.0);
              for (unsigned int d = 0; d < 3; ++d)
                distance2 += (point[d] - sphere[d]) * (point[d] - sphere[d]);
              L limit2 = sphere[3];
              if (own)
              {
                L r;
                __builtin_memcpy(&r, &reaches[e], sizeof(L));
                limit2 = (r + widen) * (r + widen) * (1 + 1e-12);
              }
              unsigned int in = lanes::bits(distance2 <= limit2);
              if (end - e < W)
                in &= (1u << (end - e)) - 1;
              for (; in != 0; in &= in - 1)
              {
                const unsigned int at = e + __builtin_ctz(in);
                f(entries[at], frames[at]);
              }
            }
          }
      }

      std::size_t
      coordinate(const double v, const unsigned int d) const
      {
        const double c = std::floor((v - lower[d]) / width);
        return static_cast<std::size_t>(
          std::clamp(c, 0.0, double(dims[d] - 1)));
      }

      double      lower[3] = {1, 1, 1}, upper[3] = {0, 0, 0};
      double      width         = 1;
      double      radius        = 0; ///< the largest search radius
      double      largest_reach = 0; ///< of reaches
      std::size_t dims[3]       = {1, 1, 1};
      UninitializedVector<unsigned int> cell_start, entries;
      /// Per entry: its segment's centre and squared search radius, its
      /// frame, and (if kept) its own reach, the reaches by themselves for
      /// whole-vector loads; neither the frames nor the reaches are
      /// checkpointed (the frames are made again before any query).
      UninitializedVector<double>       spheres;
      UninitializedVector<SegmentFrame> frames;
      UninitializedVector<double>       reaches;
    };

    /// By decreasing radius; none when there is no segment.
    std::vector<Level> levels;
  };
} // namespace hyfrac

#endif
