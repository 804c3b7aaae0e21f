#ifndef hyfrac_base_all_gather_h
#define hyfrac_base_all_gather_h

#include <mpi.h>
#include <type_traits>
#include <vector>

namespace hyfrac
{
  // Plain records (trivially copyable) over MPI, sent as bytes.

  /// The concatenation, in rank order, of every rank's @p mine (plain
  /// records, sent as bytes: no serialisation), into @p all: a vector kept
  /// from one call to the next keeps its memory.
  template <typename T, typename Mine, typename All>
  void
  all_gather_records(const MPI_Comm              communicator,
                     const std::vector<T, Mine> &mine,
                     std::vector<T, All>        &all)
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

  /// Sends @p parts[r] to rank r (plain records, as bytes) and returns what
  /// every rank sent here, in rank order; @p received: how many records
  /// came from each rank.
  template <typename T>
  std::vector<T>
  all_to_all_records(const MPI_Comm                     communicator,
                     const std::vector<std::vector<T>> &parts,
                     std::vector<int>                  &received)
  {
    static_assert(std::is_trivially_copyable_v<T>);
    const int        ranks = parts.size();
    std::vector<int> bytes(ranks), send_at(ranks), receive_at(ranks),
      received_bytes(ranks);
    std::vector<T> out;
    for (int r = 0; r < ranks; ++r)
    {
      bytes[r]   = parts[r].size() * sizeof(T);
      send_at[r] = out.size() * sizeof(T);
      out.insert(out.end(), parts[r].begin(), parts[r].end());
    }
    MPI_Alltoall(bytes.data(),
                 1,
                 MPI_INT,
                 received_bytes.data(),
                 1,
                 MPI_INT,
                 communicator);
    int total = 0;
    received.resize(ranks);
    for (int r = 0; r < ranks; ++r)
    {
      receive_at[r] = total;
      total += received_bytes[r];
      received[r] = received_bytes[r] / sizeof(T);
    }
    std::vector<T> in(total / sizeof(T));
    MPI_Alltoallv(out.data(),
                  bytes.data(),
                  send_at.data(),
                  MPI_BYTE,
                  in.data(),
                  received_bytes.data(),
                  receive_at.data(),
                  MPI_BYTE,
                  communicator);
    return in;
  }
} // namespace hyfrac

#endif
