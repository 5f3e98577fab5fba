#include "qnav/evaluation/thread_share.hpp"

#include <signal.h>
#include <sys/types.h>

#include <atomic>
#include <cstring>

namespace qnav {

namespace {
std::atomic<int> g_share{0};
static_assert(std::atomic<int>::is_always_lock_free, "the share is set from a signal handler");

void on_share_signal(int, siginfo_t* info, void*) {
  if (!info || info->si_code != SI_QUEUE) return;  // a plain kill -USR1 carries no count
  const int n = info->si_value.sival_int;
  if (n >= 1 && n <= 1024) g_share.store(n, std::memory_order_relaxed);
}
}  // namespace

int thread_share() { return g_share.load(std::memory_order_relaxed); }

void set_thread_share(int threads) { g_share.store(threads, std::memory_order_relaxed); }

void accept_thread_share_signal() {
  struct sigaction sa;
  std::memset(&sa, 0, sizeof sa);
  sa.sa_sigaction = on_share_signal;
  sa.sa_flags = SA_SIGINFO | SA_RESTART;  // interrupted system calls resume
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGUSR1, &sa, nullptr);
}

bool send_thread_share(int pid, int threads) {
  union sigval v;
  v.sival_int = threads;
  return ::sigqueue(static_cast<pid_t>(pid), SIGUSR1, v) == 0;
}

}  // namespace qnav
