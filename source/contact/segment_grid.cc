#include <hyfrac/base/checkpoint_archive.h>
#include <hyfrac/contact/segment_grid.h>

namespace hyfrac
{
  using namespace dealii;

  SegmentGrid::SegmentGrid(const std::vector<unsigned int> &members,
                           const double                    *centre,
                           const Radii                     &radii)
  {
    double largest = 0;
    for (const unsigned int s : members)
      largest = std::max(largest, radii.search(s));
    // Level k: radii in (largest / 2^(k+1), largest / 2^k]; the last
    // takes the rest.
    constexpr unsigned int                 n_levels = 12;
    std::vector<std::vector<unsigned int>> by_level(n_levels);
    for (const unsigned int s : members)
    {
      unsigned int k      = 0;
      const double search = radii.search(s);
      for (double r = largest / 2; k + 1 < n_levels && search <= r; r /= 2)
        ++k;
      by_level[k].push_back(s);
    }
    for (const auto &level_members : by_level)
      if (!level_members.empty())
        levels.emplace_back(level_members, centre, radii);
  }

  SegmentGrid::Level::Level(const std::vector<unsigned int> &members,
                            const double                    *centre,
                            const Radii                     &radii)
  {
    for (unsigned int d = 0; d < 3; ++d)
    {
      lower[d] = std::numeric_limits<double>::max();
      upper[d] = -lower[d];
    }
    for (const unsigned int s : members)
    {
      radius = std::max(radius, radii.search(s));
      if (radii.own)
        largest_reach = std::max(largest_reach, radii.own_reach(s));
      for (unsigned int d = 0; d < 3; ++d)
      {
        lower[d] = std::min(lower[d], centre[3 * s + d]);
        upper[d] = std::max(upper[d], centre[3 * s + d]);
      }
    }
    double extent = 0;
    for (unsigned int d = 0; d < 3; ++d)
      extent = std::max(extent, upper[d] - lower[d]);
    width = radius > 0 ? radius / 2 : std::max(extent, 1.0);
    // Sparse scenes (bodies far apart) would make most cells empty.
    double cells = 1;
    for (unsigned int d = 0; d < 3; ++d)
      cells *= (upper[d] - lower[d]) / width + 1;
    const double most = 2.0 * members.size() + 64;
    if (cells > most)
      width *= std::cbrt(cells / most);
    for (unsigned int d = 0; d < 3; ++d)
      dims[d] = static_cast<std::size_t>((upper[d] - lower[d]) / width) + 1;
    const std::size_t         n_cells = dims[0] * dims[1] * dims[2];
    std::vector<unsigned int> cell_of(members.size());
    cell_start.assign(n_cells + 1, 0);
    for (std::size_t k = 0; k < members.size(); ++k)
    {
      const double *c = &centre[3 * members[k]];
      cell_of[k]
        = coordinate(c[0], 0)
          + dims[0] * (coordinate(c[1], 1) + dims[1] * coordinate(c[2], 2));
      ++cell_start[cell_of[k] + 1];
    }
    for (std::size_t c = 0; c < n_cells; ++c)
      cell_start[c + 1] += cell_start[c];
    // Whole fours past the last entry, out of every sphere's reach,
    // for the query's loads.
    constexpr unsigned int W = lanes::n_lanes;
    entries.resize(members.size());
    // cell_start[c + 1] as the cursor of cell c, then each start
    // back in its place.
    for (std::size_t k = 0; k < members.size(); ++k)
      entries[cell_start[cell_of[k]]++] = members[k];
    for (std::size_t c = n_cells; c > 0; --c)
      cell_start[c] = cell_start[c - 1];
    cell_start[0] = 0;
    spheres.resize(4 * (members.size() + W));
    reaches.resize(radii.own ? members.size() + W : 0);
    chunks::for_each_index(members.size() + W,
                           [&](const std::size_t e)
                           {
                             if (e >= members.size())
                             {
                               std::fill_n(
                                 &spheres[4 * e],
                                 4,
                                 std::numeric_limits<double>::quiet_NaN());
                               if (radii.own)
                                 reaches[e] = 0;
                               return;
                             }
                             const unsigned int s = entries[e];
                             std::copy_n(&centre[3 * s], 3, &spheres[4 * e]);
                             const double search = radii.search(s);
                             spheres[4 * e + 3]  = search * search;
                             if (radii.own)
                               reaches[e] = radii.own_reach(s);
                           });
  }

  void
  SegmentGrid::save(CheckpointWriter &out) const
  {
    out.put("contact/grid/levels", levels.size());
    for (std::size_t k = 0; k < levels.size(); ++k)
      levels[k].save(out, "contact/grid/" + std::to_string(k) + "/");
  }

  void
  SegmentGrid::load(CheckpointReader &in)
  {
    std::size_t n = 0;
    in.get("contact/grid/levels", n);
    levels.resize(n);
    for (std::size_t k = 0; k < n; ++k)
      levels[k].load(in, "contact/grid/" + std::to_string(k) + "/");
  }

  void
  SegmentGrid::Level::save(CheckpointWriter  &out,
                           const std::string &prefix) const
  {
    out.put(prefix + "box",
            std::vector<double>{lower[0],
                                lower[1],
                                lower[2],
                                upper[0],
                                upper[1],
                                upper[2],
                                width,
                                radius});
    out.put(prefix + "dims", std::vector<std::size_t>(dims, dims + 3));
    out.put(prefix + "cell_start", cell_start);
    out.put(prefix + "entries", entries);
    out.put(prefix + "spheres",
            std::vector<double>(spheres.begin(),
                                spheres.begin() + 4 * entries.size()));
  }

  void
  SegmentGrid::Level::load(CheckpointReader &in, const std::string &prefix)
  {
    std::vector<double>      box;
    std::vector<std::size_t> n;
    in.get(prefix + "box", box);
    in.get(prefix + "dims", n);
    in.get(prefix + "cell_start", cell_start);
    in.get(prefix + "entries", entries);
    in.get(prefix + "spheres", spheres);
    AssertThrow(box.size() == 8 && n.size() == 3
                  && spheres.size() == 4 * entries.size(),
                ExcMessage("the contact grid of the checkpoint is not "
                           "this version's"));
    spheres.resize(4 * (entries.size() + lanes::n_lanes),
                   std::numeric_limits<double>::quiet_NaN());
    std::copy_n(box.begin(), 3, lower);
    std::copy_n(box.begin() + 3, 3, upper);
    width  = box[6];
    radius = box[7];
    std::copy_n(n.begin(), 3, dims);
  }
} // namespace hyfrac
