#ifndef hyfrac_base_uninitialized_vector_h
#define hyfrac_base_uninitialized_vector_h

#include <memory>
#include <new>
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

    template <typename U>
    void
    construct(U *const p)
    {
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
