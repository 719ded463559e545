// Mapping a large buffer's pages in one call before it is written.
#pragma once

#include <cstddef>
#include <vector>

namespace pcm {

// Asks the kernel to map the pages of [data, data + bytes) for writing now, in one call
// (MADV_POPULATE_WRITE), instead of one page fault per 4 KiB page as they are first written; on
// a virtual machine a fault costs about 10 µs, a 12 MB array 30 ms. Contents do not change.
// Only for buffers that will be written whole: the pages become resident. Skips small ranges;
// a no-op where the kernel does not support it.
void PrefaultForWriting(void* data, size_t bytes);

// v.reserve(n), with the new capacity prefaulted (PrefaultForWriting).
template <typename T, typename Allocator>
void ReserveForWriting(std::vector<T, Allocator>& v, size_t n) {
  const size_t before = v.capacity();
  v.reserve(n);
  if (v.capacity() == before) return;
  PrefaultForWriting(v.data() + v.size(), (v.capacity() - v.size()) * sizeof(T));
}

// v.resize(n) and v.assign(n, value), which write every new element, with the pages prefaulted.
template <typename T, typename Allocator>
void ResizeForWriting(std::vector<T, Allocator>& v, size_t n) {
  ReserveForWriting(v, n);
  v.resize(n);
}
template <typename T, typename Allocator>
void AssignForWriting(std::vector<T, Allocator>& v, size_t n, const T& value) {
  ReserveForWriting(v, n);
  v.assign(n, value);
}

}  // namespace pcm
