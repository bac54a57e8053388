#pragma once
#include <memory>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

#include "staggered_allocator.hpp"

namespace silodem {

/// An allocator whose construct() without arguments default-initialises: a vector of numbers
/// that grows leaves its new elements unwritten instead of zeroing them (for arrays sized
/// ahead and then written, such as the near list's room for every candidate).
template <class T, class Base = std::allocator<T>>
class DefaultInitAllocator : public Base {
  using Traits = std::allocator_traits<Base>;

 public:
  template <class U>
  struct rebind {
    using other = DefaultInitAllocator<U, typename Traits::template rebind_alloc<U>>;
  };
  using Base::Base;

  template <class U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    Traits::construct(static_cast<Base&>(*this), p, std::forward<Args>(args)...);
  }
};

/// A std::vector whose resize() does not write the elements it adds.
template <class T>
using DefaultInitVector = std::vector<T, DefaultInitAllocator<T>>;

/// The same, placed by StaggeredAllocator (arrays read and written together by one loop).
template <class T>
using StaggeredDefaultInitVector = std::vector<T, DefaultInitAllocator<T, StaggeredAllocator<T>>>;

}  // namespace silodem
