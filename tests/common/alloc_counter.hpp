// Counts heap allocations of the whole process (including libhierface and
// Eigen, which call malloc directly) while gCountAllocs is set, so tests can
// check that hot paths do not allocate. glibc only; elsewhere
// HF_CAN_COUNT_ALLOCS stays undefined and such tests are left out.
//
// Include it in exactly ONE translation unit per test executable: it
// replaces malloc/calloc/realloc/free for the whole program.
#pragma once

#include <atomic>
#include <cstddef>

#if defined(__GLIBC__)
extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);
extern "C" void __libc_free(void*);

namespace hf::test {
inline std::atomic<bool> gCountAllocs{false};
inline std::atomic<long> gAllocs{0};
}  // namespace hf::test

extern "C" void* malloc(std::size_t size)
{
    if (hf::test::gCountAllocs.load(std::memory_order_relaxed)) hf::test::gAllocs.fetch_add(1);
    return __libc_malloc(size);
}
extern "C" void* calloc(std::size_t n, std::size_t size)
{
    if (hf::test::gCountAllocs.load(std::memory_order_relaxed)) hf::test::gAllocs.fetch_add(1);
    return __libc_calloc(n, size);
}
extern "C" void* realloc(void* p, std::size_t size)
{
    if (hf::test::gCountAllocs.load(std::memory_order_relaxed)) hf::test::gAllocs.fetch_add(1);
    return __libc_realloc(p, size);
}
extern "C" void free(void* p)
{
    __libc_free(p);
}
using hf::test::gAllocs;
using hf::test::gCountAllocs;
#define HF_CAN_COUNT_ALLOCS 1
#endif
