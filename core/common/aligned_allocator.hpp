#pragma once
// A std::allocator that places arrays on cache-line (or wider) boundaries, so that a
// fixed-size record per element of an array never straddles more lines than it must.
#include <cstddef>
#include <new>

namespace demvof {

template <class T, std::size_t Alignment = 64>
struct AlignedAllocator {
  static_assert(Alignment >= alignof(T) && (Alignment & (Alignment - 1)) == 0);
  using value_type = T;
  template <class U>
  struct rebind {
    using other = AlignedAllocator<U, Alignment>;
  };
  AlignedAllocator() = default;
  template <class U>
  AlignedAllocator(const AlignedAllocator<U, Alignment>&) noexcept {}
  T* allocate(std::size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t(Alignment))); }
  void deallocate(T* p, std::size_t) noexcept { ::operator delete(p, std::align_val_t(Alignment)); }
  template <class U>
  bool operator==(const AlignedAllocator<U, Alignment>&) const noexcept { return true; }
  template <class U>
  bool operator!=(const AlignedAllocator<U, Alignment>&) const noexcept { return false; }
};

}  // namespace demvof
