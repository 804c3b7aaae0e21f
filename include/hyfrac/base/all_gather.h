#ifndef hyfrac_base_all_gather_h
#define hyfrac_base_all_gather_h

#include <mpi.h>
#include <type_traits>
#include <vector>

namespace hyfrac
{
  /// The concatenation, in rank order, of every rank's @p mine (plain
  /// records, sent as bytes: no serialisation), into @p all: a vector kept
  /// from one call to the next keeps its memory.
  template <typename T>
  void
  all_gather_records(const MPI_Comm        communicator,
                     const std::vector<T> &mine,
                     std::vector<T>       &all)
  {
    static_assert(std::is_trivially_copyable_v<T>);
    int n_ranks;
    MPI_Comm_size(communicator, &n_ranks);
    const int        bytes = mine.size() * sizeof(T);
    std::vector<int> counts(n_ranks), offsets(n_ranks + 1, 0);
    MPI_Allgather(&bytes, 1, MPI_INT, counts.data(), 1, MPI_INT, communicator);
    for (int r = 0; r < n_ranks; ++r)
      offsets[r + 1] = offsets[r] + counts[r];
    all.resize(offsets[n_ranks] / sizeof(T));
    MPI_Allgatherv(mine.data(),
                   bytes,
                   MPI_BYTE,
                   all.data(),
                   counts.data(),
                   offsets.data(),
                   MPI_BYTE,
                   communicator);
  }

  template <typename T>
  std::vector<T>
  all_gather_records(const MPI_Comm communicator, const std::vector<T> &mine)
  {
    std::vector<T> all;
    all_gather_records(communicator, mine, all);
    return all;
  }
} // namespace hyfrac

#endif
