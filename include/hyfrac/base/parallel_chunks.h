#ifndef hyfrac_base_parallel_chunks_h
#define hyfrac_base_parallel_chunks_h

#include <algorithm>
#include <cstddef>
#include <deal.II/base/parallel.h>
#include <vector>

namespace hyfrac
{
  /**
   * Loops over fixed chunks of an index range on all threads (deal.II's
   * parallel::apply_to_subranges underneath): the chunks, and so which
   * items go together and in which order their outputs are joined, depend
   * on the range only, never on the number of threads.
   */
  namespace chunks
  {
    /// Runs @p work(k) for every k in [0, @p n) on all threads, in ranges
    /// of at least @p grain: for the loops that write a fresh array first
    /// (UninitializedVector), so that its page faults are taken on every
    /// thread.
    template <typename Work>
    void
    for_each_index(const std::size_t n,
                   const Work       &work,
                   const std::size_t grain = 4096)
    {
      dealii::parallel::apply_to_subranges(
        std::size_t(0),
        n,
        [&](const std::size_t begin, const std::size_t end)
        {
          for (std::size_t k = begin; k < end; ++k)
            work(k);
        },
        grain);
    }

    /// The size of in_parts()' chunks (and of the parts of the hits whose
    /// contact laws SurfaceContact works out on all threads).
    constexpr std::size_t chunk_size = 512;

    /// The number of in_parts()' chunks of @p n items.
    constexpr std::size_t
    n_chunks(const std::size_t n)
    {
      return (n + chunk_size - 1) / chunk_size;
    }

    /// Runs @p work(k) for every k in [0, @p n) on all threads, one part
    /// per task.
    template <typename Work>
    void
    each_part(const std::size_t n, const Work &work)
    {
      for_each_index(n, work, 1);
    }

    /// Runs @p work(begin, end, out) over fixed chunks of [0, n) on all
    /// threads and concatenates the outputs in chunk order into @p all:
    /// the same result on any number of threads. @p parts holds the
    /// chunks' outputs; kept from one call to the next (with @p all), they
    /// keep their memory: no vector grows again at every step.
    template <typename Item, typename Work>
    void
    in_parts(const std::size_t               n,
             const Work                     &work,
             std::vector<std::vector<Item>> &parts)
    {
      constexpr std::size_t chunk = chunk_size;
      parts.resize(n_chunks(n));
      each_part(parts.size(),
                [&](const std::size_t k)
                {
                  parts[k].clear();
                  work(k * chunk, std::min(n, (k + 1) * chunk), parts[k]);
                });
    }

    /// The parts of in_parts() joined in chunk order into @p all.
    template <typename Item>
    void
    join(const std::vector<std::vector<Item>> &parts, std::vector<Item> &all)
    {
      std::size_t total = 0;
      for (const auto &part : parts)
        total += part.size();
      all.clear();
      all.reserve(total);
      for (const auto &part : parts)
        all.insert(all.end(), part.begin(), part.end());
    }

    template <typename Item, typename Work>
    void
    in_order(const std::size_t               n,
             const Work                     &work,
             std::vector<std::vector<Item>> &parts,
             std::vector<Item>              &all)
    {
      in_parts(n, work, parts);
      join(parts, all);
    }

    template <typename Item, typename Work>
    std::vector<Item>
    in_order(const std::size_t n, const Work &work)
    {
      std::vector<std::vector<Item>> parts;
      std::vector<Item>              all;
      in_order(n, work, parts, all);
      return all;
    }
  } // namespace chunks
} // namespace hyfrac

#endif
