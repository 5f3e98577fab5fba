#pragma once
// The cores a `qnav eval` worker process may use for its parallel stages, handed out by its
// parent while the run goes on. N workers on C cores each render on C / N threads; once the
// episodes have all been handed out and some workers are idle, the parent gives the busy ones
// the idle ones' cores (a SIGUSR1 carrying the new count), so the last episodes of a run do not
// leave cores unused (docs/evaluation_at_scale.md). How many threads render a frame does not
// change what is rendered, so nothing an agent observes depends on the share.
namespace qnav {

// The share the parent last gave this process; 0 while none was given (stages keep their own
// setting). A stage may use more threads than its own setting up to this, never fewer.
int thread_share();
// Sets the share (async-signal-safe: a lock-free atomic store).
void set_thread_share(int threads);
// Lets a SIGUSR1 sent with sigqueue(pid, SIGUSR1, {.sival_int = n}) set the share to n (n in
// 1..1024; other values are ignored). Called by a worker before it tells its parent it is ready.
void accept_thread_share_signal();
// What the parent sends: false where the process is gone.
bool send_thread_share(int pid, int threads);

}  // namespace qnav
