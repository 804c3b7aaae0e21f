#ifndef hyfrac_base_uninitialized_vector_h
#define hyfrac_base_uninitialized_vector_h

#include <cstring>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

namespace hyfrac
{
  /**
   * std::allocator, but resize() and the size constructor default-initialise
   * the new elements instead of value-initialising them: plain records and
   * numbers are left as they are, for the loop that writes every element
   * next. That loop, on all threads, is then the first to touch the memory:
   * a fresh array's page faults (3 to 9 us each on the development VM) are
   * taken on every thread, not in a serial zeroing pass first
   * (doc/performance.md). Types with default member
   * initialisers still get them.
   */
  template <typename T>
  struct DefaultInitAllocator : std::allocator<T>
  {
    template <typename U>
    struct rebind
    {
      using other = DefaultInitAllocator<U>;
    };

    DefaultInitAllocator() = default;
    template <typename U>
    DefaultInitAllocator(const DefaultInitAllocator<U> &) noexcept
    {
    }

    /// In a Debug build a new plain element is filled with 0xff bytes (a
    /// NaN for a double, the largest value for an unsigned integer), so
    /// that a read before the loop that must write it shows in the results
    /// or in an index check, instead of reading whatever the memory held.
    template <typename U>
    void
    construct(U *const p)
    {
#ifdef DEBUG
      if constexpr (std::is_trivially_default_constructible_v<U>)
        std::memset(static_cast<void *>(p), 0xff, sizeof(U));
#endif
      ::new (static_cast<void *>(p)) U;
    }
    template <typename U, typename... Args>
    void
    construct(U *const p, Args &&...args)
    {
      ::new (static_cast<void *>(p)) U(std::forward<Args>(args)...);
    }
  };

  /// A vector whose resize() leaves plain elements unset (see
  /// DefaultInitAllocator): every element must be written before it is read.
  template <typename T>
  using UninitializedVector = std::vector<T, DefaultInitAllocator<T>>;
} // namespace hyfrac

#endif
