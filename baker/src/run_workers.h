// Runs task(0) … task(workers − 1), task(0) on the calling thread and the
// others on threads of their own, and returns when all are done. A thread
// that cannot be started is not an error: the calling thread runs its task
// instead. Callers give each task a disjoint part of the work, so the result
// does not depend on which thread ran it.
#pragma once

#include <cstdint>
#include <system_error>
#include <thread>
#include <vector>

namespace shellik::baker::detail {

template <typename Task>
void run_workers(std::int64_t workers, const Task& task) {
  std::vector<std::thread> pool;
  std::int64_t w = 1;
  try {
    for (; w < workers; ++w) pool.emplace_back([&task, w] { task(w); });
  } catch (const std::system_error&) {
    for (; w < workers; ++w) task(w);
  }
  task(0);
  for (std::thread& t : pool) t.join();
}

}  // namespace shellik::baker::detail
