#include <algorithm>
#include <cmath>
#include <deal.II/base/parallel.h>
#include <hyfrac/particles/neighbour_list.h>
#include <mutex>

namespace hyfrac
{
  void
  NeighbourList::build(const std::size_t  n,
                       const double      *x,
                       const double      *radius,
                       const double       reach,
                       const double       skin,
                       const bool         own_radius,
                       const unsigned int padding,
                       const std::size_t  n_listed)
  {
    ++builds;
    valid      = true;
    half_skin2 = 0.25 * skin * skin;
    built_at.assign(x, x + 3 * n);
    offset.assign(n + 1, 0);
    entries.clear();
    if (n == 0)
      return;
    const Cells cells = make_cells(n, x, radius, reach, skin);
    sort_into_cells(cells, n, x, radius);
    list_neighbours(cells, n, reach, skin, own_radius, padding, n_listed);
  }

  NeighbourList::Cells
  NeighbourList::make_cells(const std::size_t n,
                            const double     *x,
                            const double     *radius,
                            const double      reach,
                            const double      skin)
  {
    Cells  cells;
    double upper[3], largest = 0;
    for (unsigned int d = 0; d < 3; ++d)
      cells.lower[d] = upper[d] = x[d];
    for (std::size_t i = 0; i < n; ++i)
    {
      for (unsigned int d = 0; d < 3; ++d)
      {
        cells.lower[d] = std::min(cells.lower[d], x[3 * i + d]);
        upper[d]       = std::max(upper[d], x[3 * i + d]);
      }
      largest = std::max(largest, radius[i]);
    }
    // Cells at least as wide as the longest reach, and not many more cells
    // than particles (a sparse cloud in a big box).
    double width = reach * largest + skin;
    double count = 1;
    for (unsigned int d = 0; d < 3; ++d)
      count *= (upper[d] - cells.lower[d]) / width + 1;
    if (count > 2.0 * n + 64)
      width *= std::cbrt(count / (2.0 * n + 64));
    cells.width = width;
    for (unsigned int d = 0; d < 3; ++d)
      cells.dims[d]
        = static_cast<unsigned int>((upper[d] - cells.lower[d]) / width) + 1;
    return cells;
  }

  void
  NeighbourList::sort_into_cells(const Cells       cells,
                                 const std::size_t n,
                                 const double     *x,
                                 const double     *radius)
  {
    const unsigned int *const dims = cells.dims;
    const std::size_t n_cells      = std::size_t(dims[0]) * dims[1] * dims[2];
    cell_of.resize(n);
    cell_start.assign(n_cells + 1, 0);
    for (std::size_t i = 0; i < n; ++i)
    {
      const double *xi = x + 3 * i;
      cell_of[i]
        = cells.coordinate(xi, 0)
          + dims[0]
              * (cells.coordinate(xi, 1) + dims[1] * cells.coordinate(xi, 2));
      ++cell_start[cell_of[i] + 1];
    }
    for (std::size_t c = 0; c < n_cells; ++c)
      cell_start[c + 1] += cell_start[c];
    sorted.resize(n);
    {
      std::vector<unsigned int> fill(cell_start.begin(), cell_start.end() - 1);
      for (std::size_t i = 0; i < n; ++i)
        sorted[fill[cell_of[i]]++] = i;
    }

    // The candidates' positions and radii in cell order: the visits
    // stream through a cell's particles instead of gathering them.
    sorted_x.resize(4 * n);
    for (std::size_t q = 0; q < n; ++q)
    {
      const unsigned int i = sorted[q];
      for (unsigned int d = 0; d < 3; ++d)
        sorted_x[4 * q + d] = x[3 * i + d];
      sorted_x[4 * q + 3] = radius[i];
    }
  }

  void
  NeighbourList::list_neighbours(const Cells        cells,
                                 const std::size_t  n,
                                 const double       reach,
                                 const double       skin,
                                 const bool         own_radius,
                                 const unsigned int padding,
                                 const std::size_t  n_listed)
  {
    const unsigned int *const dims = cells.dims;
    // The particle at position q's neighbours, in a fixed order.
    const auto visit = [&](const unsigned int q, const auto &take)
    {
      const double *const xq   = &sorted_x[4 * q];
      const int           c[3] = {int(cells.coordinate(xq, 0)),
                                  int(cells.coordinate(xq, 1)),
                                  int(cells.coordinate(xq, 2))};
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx)
          {
            const int cx = c[0] + dx, cy = c[1] + dy, cz = c[2] + dz;
            if (cx < 0 || cy < 0 || cz < 0 || cx >= int(dims[0])
                || cy >= int(dims[1]) || cz >= int(dims[2]))
              continue;
            const std::size_t cell
              = cx + dims[0] * (cy + std::size_t(dims[1]) * cz);
            for (unsigned int k = cell_start[cell]; k < cell_start[cell + 1];
                 ++k)
            {
              if (k == q)
                continue;
              const double *const xj = &sorted_x[4 * k];
              const double sigma = own_radius ? xq[3] : 0.5 * (xq[3] + xj[3]);
              const double limit = reach * sigma + skin;
              double       r2    = 0;
              for (unsigned int d = 0; d < 3; ++d)
              {
                const double delta = xq[d] - xj[d];
                r2 += delta * delta;
              }
              if (r2 < limit * limit)
                take(k);
            }
          }
    };
    // One visit per particle: each range of positions fills its own lists,
    // which are then placed by position. The result does not depend on how
    // the ranges were cut.
    struct Range
    {
      unsigned int              begin;
      std::vector<unsigned int> entries; ///< the range's padded lists
    };
    std::vector<Range> ranges;
    std::mutex         ranges_mutex;
    dealii::parallel::apply_to_subranges(
      0U,
      static_cast<unsigned int>(n),
      [&](const unsigned int begin, const unsigned int end)
      {
        Range range{begin, {}};
        // Lists are about 20 long with the default skin.
        range.entries.reserve(std::size_t(24) * (end - begin));
        for (unsigned int q = begin; q < end; ++q)
        {
          const std::size_t first = range.entries.size();
          if (sorted[q] < n_listed)
            visit(q, [&](const unsigned int j) { range.entries.push_back(j); });
          // Padded to whole groups of lanes with the sentinel n.
          while ((range.entries.size() - first) % padding != 0)
            range.entries.push_back(n);
          offset[q + 1] = range.entries.size() - first;
        }
        std::lock_guard<std::mutex> lock(ranges_mutex);
        ranges.push_back(std::move(range));
      },
      1024);
    for (std::size_t i = 0; i < n; ++i)
      offset[i + 1] += offset[i];
    entries.resize(offset[n]);
    dealii::parallel::apply_to_subranges(
      std::size_t(0),
      ranges.size(),
      [&](const std::size_t begin, const std::size_t end)
      {
        for (std::size_t r = begin; r < end; ++r)
          std::copy(ranges[r].entries.begin(),
                    ranges[r].entries.end(),
                    entries.begin() + offset[ranges[r].begin]);
      },
      1);
  }

  bool
  NeighbourList::needs_rebuild(const std::size_t n, const double *x) const
  {
    return 3 * n != built_at.size() || moved_too_far(n, x);
  }

  bool
  NeighbourList::moved_too_far(const std::size_t n, const double *x) const
  {
    if (!valid || 3 * n > built_at.size())
      return true;
    const unsigned int moved
      = dealii::parallel::accumulate_from_subranges<unsigned int>(
        [&](const std::size_t begin, const std::size_t end)
        {
          unsigned int count = 0;
          for (std::size_t i = 3 * begin; i < 3 * end; i += 3)
          {
            const double dx = x[i] - built_at[i],
                         dy = x[i + 1] - built_at[i + 1],
                         dz = x[i + 2] - built_at[i + 2];
            count += dx * dx + dy * dy + dz * dz > half_skin2;
          }
          return count;
        },
        std::size_t(0),
        n,
        4096);
    return moved > 0;
  }
} // namespace hyfrac
