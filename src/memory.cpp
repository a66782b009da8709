// Kernels of pvtexmap.memory: the cache of large blocks behind the arrays pvtexmap
// returns (see the module notes of pvtexmap.memory).
//
// A block goes back to the cache when the last array using it dies (the owner of
// the numpy arrays made from it is a capsule), and the next request of about its
// size takes it again: its pages are already backed, so no call pays for faulting
// them in. The freed blocks held stay under a limit, the oldest let go first.
#include "common.hpp"

#include <mutex>
#include <new>
#include <unordered_map>

#if defined(__linux__)
#include <sys/mman.h>
#endif
#if defined(_WIN32)
#include <malloc.h>
#endif

// trace.c: tracemalloc sees the arrays on a block from when they are made until
// the block comes back
extern "C" void pvtexmap_trace(void *block, size_t nbytes);
extern "C" void pvtexmap_untrace(void *block);

namespace pvtexmap {
namespace {

constexpr size_t kGrain = size_t(2) << 20;  // blocks are whole 2 MiB huge pages

void *allocate(size_t size) {
    void *p = nullptr;
#if defined(_WIN32)
    p = _aligned_malloc(size, kGrain);
#else
    if (posix_memalign(&p, kGrain, size) != 0) p = nullptr;
#endif
    if (p == nullptr) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    madvise(p, size, MADV_HUGEPAGE);  // a hint, the one numpy gives its large arrays
#endif
    return p;
}

void deallocate(void *p) noexcept {
#if defined(_WIN32)
    _aligned_free(p);
#else
    std::free(p);
#endif
}

class Pool {
  public:
    // Never destroyed: arrays can die after static destructors have run.
    static Pool &get() {
        static Pool *pool = new Pool();
        return *pool;
    }

    // A block of at least ``nbytes``: a held one of at most a quarter more, else new.
    void *take(size_t nbytes) {
        const size_t size = (std::max<size_t>(nbytes, 1) + kGrain - 1) / kGrain * kGrain;
        std::lock_guard<std::mutex> lock(mutex_);
        size_t best = held_blocks_.size();
        for (size_t k = 0; k < held_blocks_.size(); ++k) {
            const size_t s = held_blocks_[k].size;
            if (s >= size && s <= size + size / 4 &&
                (best == held_blocks_.size() || s < held_blocks_[best].size))
                best = k;
        }
        Block block;
        if (best < held_blocks_.size()) {
            block = held_blocks_[best];
            held_blocks_.erase(held_blocks_.begin() + (std::ptrdiff_t)best);
            held_ -= block.size;
        } else {
            block = {allocate(size), size, 0};
        }
        try {
            used_.emplace(block.p, block.size);
        } catch (...) {
            deallocate(block.p);
            throw;
        }
        in_use_ += block.size;
        return block.p;
    }

    // The last array on block p died: hold it for the next request, or free it.
    void give_back(void *p) noexcept {
        std::lock_guard<std::mutex> lock(mutex_);
        auto it = used_.find(p);
        if (it == used_.end()) return;  // not ours: cannot happen
        const size_t size = it->second;
        used_.erase(it);
        in_use_ -= size;
        if (size > limit_) return deallocate(p);
        try {
            held_blocks_.push_back({p, size, ++clock_});
        } catch (...) {
            return deallocate(p);
        }
        held_ += size;
        trim();
    }

    // Set the limit (bytes of freed blocks held; negative: leave it); returns the old one.
    size_t set_limit(int64_t limit) {
        std::lock_guard<std::mutex> lock(mutex_);
        const size_t old = limit_;
        if (limit >= 0) {
            limit_ = (size_t)limit;
            trim();
        }
        return old;
    }

    std::array<int64_t, 3> state() {
        std::lock_guard<std::mutex> lock(mutex_);
        return {(int64_t)limit_, (int64_t)held_, (int64_t)in_use_};
    }

  private:
    struct Block {
        void *p;
        size_t size;
        uint64_t stamp;  // when it came back (larger: later)
    };

    // Free the oldest held blocks until the rest fit under the limit (mutex held).
    void trim() noexcept {
        while (held_ > limit_) {
            auto oldest = std::min_element(held_blocks_.begin(), held_blocks_.end(),
                                           [](const Block &a, const Block &b) { return a.stamp < b.stamp; });
            held_ -= oldest->size;
            deallocate(oldest->p);
            held_blocks_.erase(oldest);
        }
    }

    std::mutex mutex_;
    std::vector<Block> held_blocks_;  // freed blocks, a few dozen at most
    std::unordered_map<void *, size_t> used_;  // blocks arrays live on, with their sizes
    size_t limit_ = 0, held_ = 0, in_use_ = 0;
    uint64_t clock_ = 0;
};

}  // namespace

void bind_memory(nb::module_ &m) {
    // Serves memory.empty: a 1-D uint8 array of ``nbytes`` on a cached block.
    m.def("cached_block", [](size_t nbytes) {
        void *p = Pool::get().take(nbytes);
        pvtexmap_trace(p, nbytes);
        nb::capsule owner(p, [](void *q) noexcept {
            pvtexmap_untrace(q);
            Pool::get().give_back(q);
        });
        return nb::ndarray<nb::numpy, uint8_t, nb::ndim<1>>(p, {nbytes}, owner);
    }, "nbytes"_a);
    // Serves memory.memory_cache: set the limit (negative: leave it), return the old one.
    m.def("cache_limit", [](int64_t limit) { return Pool::get().set_limit(limit); }, "limit"_a);
    // Serves memory.memory_cache: (limit, bytes held, bytes in use by live arrays).
    m.def("cache_state", [] { return Pool::get().state(); });
}

}  // namespace pvtexmap
