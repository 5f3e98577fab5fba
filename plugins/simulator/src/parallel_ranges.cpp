#include "qnav/sim/parallel_ranges.hpp"

#include <condition_variable>
#include <cstdint>

namespace qnav::sim::detail {

namespace {

// Threads that wait for the next call's slices. One call at a time: a caller takes `serving`
// with try_lock and, when another caller holds it, runs its slices on threads of its own.
class RangePool {
 public:
  ~RangePool() {
    {
      std::lock_guard<std::mutex> lock(m_);
      stop_ = true;
    }
    wake_.notify_all();
    for (auto& t : threads_) t.join();
  }

  bool run(std::size_t k, const std::function<void(std::size_t)>& job) {
    std::unique_lock<std::mutex> serving(serving_, std::try_to_lock);
    if (!serving.owns_lock()) return false;
    {
      std::lock_guard<std::mutex> lock(m_);
      while (threads_.size() + 1 < k) {
        const std::size_t index = threads_.size() + 1;
        threads_.emplace_back([this, index] { loop(index); });
      }
      job_ = &job;
      slices_ = k;
      pending_ = k - 1;
      ++generation_;
    }
    wake_.notify_all();
    job(0);
    std::unique_lock<std::mutex> lock(m_);
    done_.wait(lock, [this] { return pending_ == 0; });
    job_ = nullptr;
    return true;
  }

 private:
  // Thread `index` runs slice `index` of every call that has that many slices.
  void loop(std::size_t index) {
    std::uint64_t seen = 0;
    std::unique_lock<std::mutex> lock(m_);
    for (;;) {
      wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      if (index >= slices_) continue;
      const std::function<void(std::size_t)>* job = job_;
      lock.unlock();
      (*job)(index);
      lock.lock();
      if (--pending_ == 0) done_.notify_one();
    }
  }

  std::mutex serving_;  // held by the call being served
  std::mutex m_;        // guards everything below
  std::condition_variable wake_, done_;
  std::vector<std::thread> threads_;
  const std::function<void(std::size_t)>* job_ = nullptr;
  std::size_t slices_ = 0, pending_ = 0;
  std::uint64_t generation_ = 0;
  bool stop_ = false;
};

}  // namespace

bool run_on_pool(std::size_t k, const std::function<void(std::size_t)>& job) {
  static RangePool pool;
  return pool.run(k, job);
}

}  // namespace qnav::sim::detail
