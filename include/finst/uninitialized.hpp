// finst — unsupervised object individuation from RGB-D sequences.
// SPDX-License-Identifier: BSD-3-Clause
//
// Buffers that are written before they are read: the voxel grid's per-point
// arrays, the PCD reader's file and decompressed bytes.
#pragma once

#include <memory>
#include <new>
#include <utility>
#include <vector>

namespace finst::detail {

/// An allocator whose resize() leaves new elements of a trivial type
/// uninitialized: for buffers that are written before they are read, so that
/// a first frame does not zero (and fault in) memory it then overwrites.
template <typename T>
struct UninitializedAllocator : std::allocator<T> {
  template <typename U>
  struct rebind {
    using other = UninitializedAllocator<U>;
  };
  UninitializedAllocator() = default;
  template <typename U>
  UninitializedAllocator(const UninitializedAllocator<U>&) noexcept {}
  template <typename U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <typename U, typename... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};
template <typename T>
using UninitializedVector = std::vector<T, UninitializedAllocator<T>>;

}  // namespace finst::detail
