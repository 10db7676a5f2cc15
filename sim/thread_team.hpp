// A persistent team of worker threads for the DEM's passes.
//
// A filling step's DEM step takes 10-100 us and runs three or four threaded
// passes. An OpenMP fork and join costs 2-4 us on the 2-core VMs measured
// (more when a thread has gone to sleep), so a team that forks per pass
// loses most of what a second core gives. These workers stay alive and spin
// between passes (a hand-off costs under a microsecond); after a while with
// nothing to do (a pass run by one thread, files being written) they block,
// so an idle team takes no CPU.
//
// Which thread runs which block never changes a result: the callers cut the
// work into blocks that fix every sum's order (see TeamSplit in sim/dem_parts.hpp).
#pragma once
#include <memory>
#include <type_traits>

namespace sim {

class ThreadTeam {
 public:
  ThreadTeam();
  ~ThreadTeam();
  // A copy is a new team of its own (threads are not shared).
  ThreadTeam(const ThreadTeam&);
  ThreadTeam& operator=(const ThreadTeam&);
  ThreadTeam(ThreadTeam&&) noexcept;
  ThreadTeam& operator=(ThreadTeam&&) noexcept;

  // Runs body(w, nw) for w = 0 .. nw - 1, w = 0 on the calling thread, and
  // returns when all have returned. An exception thrown by a body is
  // rethrown here (the first one); a body that calls barrier() must not throw
  // before it (the others would wait there). nw <= 1 calls body(0, 1)
  // directly. The body is called through a plain function pointer: a pass
  // costs no allocation.
  template <class F>
  void run(int nw, F&& body) {
    if (nw <= 1) {
      nw_ = 1;
      body(0, 1);
      return;
    }
    nw_ = nw;
    using Body = std::remove_reference_t<F>;
    run_on_workers(nw, const_cast<void*>(static_cast<const void*>(&body)),
                   [](void* b, int w, int n) { (*static_cast<Body*>(b))(w, n); });
  }
  // Inside run(): returns once all nw threads of the run have reached it.
  void barrier();

 private:
  struct Impl;
  void run_on_workers(int nw, void* body, void (*call)(void*, int, int));
  std::unique_ptr<Impl> impl_;
  int nw_ = 1;  // threads of the current run (read by barrier(); published to the workers with the run)
};

}  // namespace sim
