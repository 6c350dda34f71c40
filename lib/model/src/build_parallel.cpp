// runParallel: the worker pool of the model build's per-node and per-task
// stages.
#include "build_stages.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <thread>

namespace hf::model::detail {

void runParallel(int n, int threads, const std::function<void(int)>& task)
{
    std::atomic<int> next{0};
    std::exception_ptr error;
    std::mutex em;
    auto worker = [&] {
        for (;;) {
            const int k = next++;
            if (k >= n) return;
            {
                std::lock_guard<std::mutex> lock(em);
                if (error) return;
            }
            try {
                task(k);
            } catch (...) {
                std::lock_guard<std::mutex> lock(em);
                if (!error) error = std::current_exception();
            }
        }
    };
    const int t = std::max(1, std::min(threads, n));
    std::vector<std::thread> pool;
    for (int k = 1; k < t; ++k) pool.emplace_back(worker);
    worker();
    for (auto& th : pool) th.join();
    if (error) std::rethrow_exception(error);
}

}  // namespace hf::model::detail
