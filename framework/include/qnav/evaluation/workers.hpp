#pragma once
// Episodes in worker processes (eval.workers, eval.episode_time_limit_s): the parent hands out
// episode ids one at a time and is the only writer of the results folder's episodes.jsonl;
// each worker is a fresh process with its own pipeline (plugins and pipelines are per process)
// that runs an episode and sends back its record. Because the parent owns the worker's
// process, it can enforce a wall-clock limit on an episode that no plugin code can be trusted
// to honour (a stuck plugin cannot be interrupted in-process), and a crash costs the worker, not
// the run. Records are summarised in the dataset's order, so the summary does not depend on
// the worker count; the episode seed comes from the episode id (navigator.cpp), so neither do
// the records. docs/evaluation_at_scale.md.
#include <string>
#include <vector>

#include "qnav/evaluation/evaluator.hpp"

namespace qnav {

// The CPUs this process may run on: its affinity mask (what Slurm's --cpus-per-task, taskset or
// a container grant), else std::thread::hardware_concurrency(); at least 1.
int available_cores();

// The file descriptor a worker talks to its parent on (a UNIX stream socket). The parent writes
// one episode id per line; the worker answers "ready" once its pipeline is built ("ready share"
// if it also takes a share of the cores by SIGUSR1, qnav/evaluation/thread_share.hpp: only such
// workers are signalled), then one "record <episode record JSON>" per episode, or
// "fatal <message>" when it cannot go on.
constexpr int kWorkerFd = 3;

struct WorkerOptions {
  // argv of one worker process: a program that serves episodes on kWorkerFd, e.g.
  // `qnav eval-worker CONFIG ...` (serve_episodes).
  std::vector<std::string> command;
  // The file execv runs ("" = command[0]). qnav gives "/proc/self/exe": its own image, even
  // when the file on disk is rebuilt or replaced while the run goes on.
  std::string executable;
  int workers = 1;                    // processes at once (fewer when fewer episodes are left)
  double episode_time_limit_s = 0.0;  // 0 = none; counted from the moment the id is sent
};

// Runs the selected episodes that the results folder does not hold yet in worker processes and
// writes the summary, like evaluate(). An episode over the time limit gets a `time_limit`
// record and its worker is killed and replaced; an episode whose worker dies gets no record
// (EvaluationReport::lost) and the rest go on. A worker's "fatal" stops the run with an Error
// carrying its message; finished records are kept.
EvaluationReport evaluate_in_workers(const std::string& config_yaml, const Dataset& dataset,
                                     const std::vector<OracleStage>& oracles, const EvaluationOptions& options,
                                     const WorkerOptions& workers);

// The worker's side, on a built pipeline: says "ready share", then runs each episode id read from
// `fd` with run_episode() and sends its record, until the parent closes its end. Throws on an
// unknown episode id or a ConfigError (the caller reports it with send_worker_fatal).
void serve_episodes(Pipeline& pipeline, const Dataset& dataset, const EvaluationOptions& options, int fd);
// Sends "fatal <message>" (newlines flattened); errors sending are ignored.
void send_worker_fatal(int fd, const std::string& message);

}  // namespace qnav
