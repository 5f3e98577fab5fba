#include "qnav/evaluation/workers.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <filesystem>
#include <map>
#include <sstream>
#include <thread>

#include "qnav/error.hpp"
#include "qnav/evaluation/thread_share.hpp"
#include "qnav/progress.hpp"

namespace qnav {

namespace {

using Clock = std::chrono::steady_clock;

// A worker that dies before it says "ready" more often than this in a row is not going to
// start (a missing library, a crash while loading plugins): stop instead of respawning forever.
constexpr int kMaxStartupDeaths = 3;
// After the last episode, idle workers get this long to exit before they are killed (a plugin
// whose destructor hangs must not hang the run).
constexpr double kExitGraceSeconds = 30.0;

std::string status_text(int status) {
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    const char* name = strsignal(sig);
    return "killed by signal " + std::to_string(sig) + (name ? std::string(" (") + name + ")" : "");
  }
  if (WIFEXITED(status)) return "exited with code " + std::to_string(WEXITSTATUS(status));
  return "ended with status " + std::to_string(status);
}

bool send_all(int fd, const std::string& text) {
  size_t done = 0;
  while (done < text.size()) {
    // MSG_NOSIGNAL: a worker (or parent) that died must not SIGPIPE the other side.
    const ssize_t n = ::send(fd, text.data() + done, text.size() - done, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<size_t>(n);
  }
  return true;
}

// Appends what one read() returns to `buffer`; false at end of file or on an error.
bool read_some(int fd, std::string& buffer) {
  char chunk[65536];
  for (;;) {
    const ssize_t n = ::read(fd, chunk, sizeof chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    buffer.append(chunk, static_cast<size_t>(n));
    return true;
  }
}

// Takes the first complete line off `buffer` (without its '\n').
bool take_line(std::string& buffer, std::string& line) {
  const size_t end = buffer.find('\n');
  if (end == std::string::npos) return false;
  line = buffer.substr(0, end);
  buffer.erase(0, end + 1);
  return true;
}

struct Worker {
  pid_t pid = -1;
  int fd = -1;
  std::string input;  // bytes read that do not make a line yet
  bool ready = false;
  bool draining = false;  // told there is no more work (its end of the socket shut)
  const Episode* episode = nullptr;
  std::string scene;  // of the last episode it was given (its scene cache holds it)
  Clock::time_point started;
  bool takes_share = false;  // it said "ready share": it accepts the share of the cores by SIGUSR1
  int share = 0;             // render threads last sent to it (0: the QNAV_RENDER_THREADS it started with)
};

// Starts `command` with one end of a socket pair as kWorkerFd. fork + execv: the child runs
// only async-signal-safe calls before exec, so a parent whose plugins started threads is safe.
Worker spawn(const std::string& executable, const std::vector<std::string>& command) {
  int sv[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0)
    throw Error(std::string("eval workers: socketpair failed: ") + std::strerror(errno));
  std::vector<char*> argv;
  for (const auto& a : command) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int err = errno;
    ::close(sv[0]);
    ::close(sv[1]);
    throw Error(std::string("eval workers: fork failed: ") + std::strerror(err));
  }
  if (pid == 0) {
    // Workers die with the parent (a cancelled Slurm job, a killed qnav eval), never orphaned.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(1);
    if (sv[1] == kWorkerFd) {
      ::fcntl(kWorkerFd, F_SETFD, 0);  // keep it across exec
    } else if (::dup2(sv[1], kWorkerFd) < 0) {
      ::_exit(126);
    }
    ::execv(executable.c_str(), argv.data());
    ::_exit(127);
  }
  ::close(sv[1]);
  Worker w;
  w.pid = pid;
  w.fd = sv[0];
  return w;
}

// Kills and reaps every worker still running when the run ends early (an exception).
struct Pool {
  std::vector<Worker> workers;
  ~Pool() {
    for (auto& w : workers) {
      if (w.pid > 0) {
        ::kill(w.pid, SIGKILL);
        int status = 0;
        ::waitpid(w.pid, &status, 0);
      }
      if (w.fd >= 0) ::close(w.fd);
    }
  }
};

int reap(Worker& w) {
  int status = 0;
  while (::waitpid(w.pid, &status, 0) < 0 && errno == EINTR) {
  }
  w.pid = -1;
  ::close(w.fd);
  w.fd = -1;
  return status;
}

std::string seconds_text(double s) {
  std::ostringstream os;
  os << s;
  return os.str();
}

}  // namespace

int available_cores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (::sched_getaffinity(0, sizeof set, &set) == 0) {
    const int n = CPU_COUNT(&set);
    if (n > 0) return n;
  }
  return std::max(1u, std::thread::hardware_concurrency());
}

EvaluationReport evaluate_in_workers(const std::string& config_yaml, const Dataset& dataset,
                                     const std::vector<OracleStage>& oracles, const EvaluationOptions& opt,
                                     const WorkerOptions& wo) {
  if (wo.command.empty()) throw Error("eval workers: no worker command");
  if (wo.workers < 1) throw Error("eval workers: " + std::to_string(wo.workers) + " workers");
  const std::string executable = wo.executable.empty() ? wo.command.front() : wo.executable;
  const DatasetStamp stamp = dataset_stamp(dataset, opt.dataset_dir);
  const ResultsWriterLock writer(opt.out_dir);
  ResultsFolder results(opt.out_dir, config_yaml, &stamp);
  const std::vector<const Episode*> selected = select_episodes_for_run(dataset, opt);
  // Workers write pictures side by side; the folders exist before any of them starts.
  if (opt.pictures) std::filesystem::create_directories(opt.out_dir / "pictures");

  EvaluationReport report;
  report.episodes = static_cast<int>(selected.size());
  Progress progress("eval", report.episodes, stderr);
  auto tick = [&](const std::string& note) {
    if (opt.progress) progress.tick(note);
  };
  std::deque<const Episode*> pending;
  for (const Episode* ep : selected) {
    if (results.is_finished(ep->episode_id)) {
      ++report.resumed;
      tick(ep->episode_id + ": already done");
    } else {
      pending.push_back(ep);
    }
  }

  Pool pool;
  const size_t slots = std::min(pending.size(), static_cast<size_t>(wo.workers));
  // Each worker renders on its share of the cores: N workers with a renderer each on every
  // core would oversubscribe them (the thread count does not change what is rendered). The
  // children inherit the variable; a value the user set is kept, and the parent's is restored.
  const char* user_threads = std::getenv("QNAV_RENDER_THREADS");
  const std::string saved_threads = user_threads ? user_threads : "";
  if (!user_threads && slots > 0)
    ::setenv("QNAV_RENDER_THREADS", std::to_string(std::max(1, available_cores() / static_cast<int>(slots))).c_str(), 1);
  struct RestoreThreads {
    bool had;
    std::string value;
    ~RestoreThreads() {
      if (had) ::setenv("QNAV_RENDER_THREADS", value.c_str(), 1);
      else ::unsetenv("QNAV_RENDER_THREADS");
    }
  } restore_threads{user_threads != nullptr, saved_threads};
  for (size_t i = 0; i < slots; ++i) pool.workers.push_back(spawn(executable, wo.command));
  int startup_deaths = 0;

  auto record_done = [&](const EpisodeRecord& record) {
    results.append(record);
    ++report.run;
    if (record.termination == Termination::error) ++report.errors;
    if (record.termination == Termination::time_limit) ++report.time_limited;
    tick(record.episode_id + ": " + (record.success ? "success" : to_string(record.termination)));
  };
  // Gives an idle worker the next episode, or tells it there is none.
  auto assign = [&](Worker& w) {
    while (!pending.empty()) {
      // The next episode of the scene this worker has loaded, if one is pending (a scene costs
      // seconds to build); else the next of a scene no other worker is on, so two workers do
      // not both build the scene whose episodes come first; else the next in order. Records
      // do not depend on the order.
      auto it = std::find_if(pending.begin(), pending.end(),
                             [&](const Episode* e) { return !w.scene.empty() && e->scene_id == w.scene; });
      if (it == pending.end())
        it = std::find_if(pending.begin(), pending.end(), [&](const Episode* e) {
          return std::none_of(pool.workers.begin(), pool.workers.end(),
                              [&](const Worker& o) { return &o != &w && o.pid > 0 && o.scene == e->scene_id; });
        });
      if (it == pending.end()) it = pending.begin();
      const Episode* ep = *it;
      pending.erase(it);
      w.episode = ep;
      w.scene = ep->scene_id;
      w.started = Clock::now();
      if (send_all(w.fd, ep->episode_id + "\n")) return;
      // The worker is gone; its end of file comes next. The episode was never started.
      pending.push_front(ep);
      w.episode = nullptr;
      return;
    }
    ::shutdown(w.fd, SHUT_WR);  // end of file: the worker exits
    w.draining = true;
  };
  // A worker that ended (end of file, or killed here): its slot gets a fresh one while work is left.
  auto replace = [&](Worker& w) {
    if (!pending.empty()) {
      w = spawn(executable, wo.command);
    } else {
      w = Worker{};
    }
  };
  auto all_done = [&]() {
    return std::none_of(pool.workers.begin(), pool.workers.end(), [](const Worker& w) { return w.pid > 0; });
  };
  Clock::time_point drain_deadline{};
  bool draining_all = false;

  while (!all_done()) {
    // Wait for a message, the next episode deadline, or the exit grace period.
    int timeout_ms = -1;
    const Clock::time_point now = Clock::now();
    auto until = [&](Clock::time_point t) {
      const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(t - now).count() + 1;
      const int m = static_cast<int>(std::max<long long>(0, ms));
      timeout_ms = timeout_ms < 0 ? m : std::min(timeout_ms, m);
    };
    for (const auto& w : pool.workers)
      if (w.pid > 0 && w.episode && wo.episode_time_limit_s > 0)
        until(w.started + std::chrono::duration_cast<Clock::duration>(
                              std::chrono::duration<double>(wo.episode_time_limit_s)));
    if (draining_all) until(drain_deadline);
    std::vector<pollfd> fds;
    std::vector<size_t> which;
    for (size_t i = 0; i < pool.workers.size(); ++i)
      if (pool.workers[i].pid > 0) {
        fds.push_back({pool.workers[i].fd, POLLIN, 0});
        which.push_back(i);
      }
    const int n = ::poll(fds.data(), fds.size(), timeout_ms);
    if (n < 0 && errno != EINTR) throw Error(std::string("eval workers: poll failed: ") + std::strerror(errno));

    for (size_t k = 0; n > 0 && k < fds.size(); ++k) {
      if (!(fds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      Worker& w = pool.workers[which[k]];
      const bool open = read_some(w.fd, w.input);
      std::string line;
      while (w.pid > 0 && take_line(w.input, line)) {
        if (line == "ready" || line == "ready share") {
          w.ready = true;
          w.takes_share = line == "ready share";
          startup_deaths = 0;
          assign(w);
        } else if (line.rfind("record ", 0) == 0) {
          if (!w.episode) throw Error("eval workers: worker " + std::to_string(w.pid) + " sent a record unasked");
          const EpisodeRecord record = record_from_json_line(line.substr(7));
          if (record.episode_id != w.episode->episode_id)
            throw Error("eval workers: worker " + std::to_string(w.pid) + " sent a record of " + record.episode_id +
                        " while running " + w.episode->episode_id);
          w.episode = nullptr;
          record_done(record);
          assign(w);
        } else if (line.rfind("fatal ", 0) == 0) {
          throw Error(line.substr(6));  // the Pool kills the others; finished records stay
        } else {
          throw Error("eval workers: worker " + std::to_string(w.pid) + " sent '" + line.substr(0, 80) + "'");
        }
      }
      if (open || w.pid <= 0) continue;
      // End of file: the worker exited or died.
      const bool was_ready = w.ready;
      const Episode* lost = w.episode;
      const int status = reap(w);
      if (lost) {
        const std::string how = "worker " + status_text(status);
        report.lost.push_back(lost->episode_id + " (" + how + ")");
        tick(lost->episode_id + ": lost, " + how);
      } else if (!was_ready && !w.draining) {
        if (++startup_deaths >= kMaxStartupDeaths)
          throw Error("eval workers: " + std::to_string(startup_deaths) + " workers in a row " + status_text(status) +
                      " before they were ready (their messages are above); command: " + wo.command[0]);
      }
      replace(w);
    }

    // Episodes over the time limit: kill the worker, record the episode, start a fresh worker.
    if (wo.episode_time_limit_s > 0) {
      const Clock::time_point t = Clock::now();
      for (auto& w : pool.workers) {
        if (w.pid <= 0 || !w.episode) continue;
        const double elapsed = std::chrono::duration<double>(t - w.started).count();
        if (elapsed < wo.episode_time_limit_s) continue;
        ::kill(w.pid, SIGKILL);
        reap(w);
        EpisodeRecord r = unjudged_record(*w.episode, Termination::time_limit,
                                          "eval.episode_time_limit_s: still running after " +
                                              seconds_text(wo.episode_time_limit_s) + " s; its worker was killed");
        r.wall_seconds = elapsed;
        record_done(r);
        replace(w);
      }
    }

    // Nothing left to hand out: the cores of the idle workers go to the busy ones (unless the
    // user fixed QNAV_RENDER_THREADS), so the last episodes of a run render on every core.
    if (pending.empty() && !user_threads) {
      const int busy = static_cast<int>(std::count_if(pool.workers.begin(), pool.workers.end(),
                                                      [](const Worker& w) { return w.pid > 0 && w.episode; }));
      const int share = busy > 0 ? std::max(1, available_cores() / busy) : 0;
      for (auto& w : pool.workers)
        if (w.pid > 0 && w.episode && w.takes_share && share > w.share && share > 1 && send_thread_share(w.pid, share))
          w.share = share;
    }

    // Everything handed out and answered: the idle workers are exiting; bound how long.
    const bool busy = std::any_of(pool.workers.begin(), pool.workers.end(),
                                  [](const Worker& w) { return w.pid > 0 && (w.episode || !w.ready); });
    if (pending.empty() && !busy && !draining_all) {
      draining_all = true;
      drain_deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>(kExitGraceSeconds));
    }
    if (draining_all && Clock::now() >= drain_deadline)
      for (auto& w : pool.workers)
        if (w.pid > 0) {
          ::kill(w.pid, SIGKILL);
          reap(w);
        }
  }
  if (opt.progress) progress.finish();

  report.summary = write_run_summary(results, selected, oracles, opt.title);
  return report;
}

void serve_episodes(Pipeline& p, const Dataset& dataset, const EvaluationOptions& opt, int fd) {
  std::map<std::string, const Episode*> by_id;
  for (const auto& e : dataset.episodes) by_id.emplace(e.episode_id, &e);
  // "ready share": this worker takes the share of the cores (thread_share.hpp) by SIGUSR1, whose
  // default action would end a worker program that does not; the parent signals only those.
  accept_thread_share_signal();
  if (!send_all(fd, "ready share\n")) return;  // the parent is gone
  std::string input, id;
  for (;;) {
    while (!take_line(input, id))
      if (!read_some(fd, input)) return;  // no more episodes
    const auto it = by_id.find(id);
    if (it == by_id.end())
      throw Error("eval worker: episode '" + id + "' is not in the dataset " + opt.dataset_dir.string());
    const EpisodeRecord record = run_episode(p, *it->second, opt);
    if (!send_all(fd, "record " + to_json_line(record) + "\n")) return;
  }
}

void send_worker_fatal(int fd, const std::string& message) {
  std::string flat = message;
  std::replace(flat.begin(), flat.end(), '\n', ' ');
  send_all(fd, "fatal " + flat + "\n");
}

}  // namespace qnav
