#pragma once
// Ctrl-C for long C++ calls made with the GIL released: a PlanOptions::interrupt that asks
// Python whether a signal arrived. Polled from the planning thread(s), so it takes the GIL,
// and at most every 50 ms, so it costs nothing measurable. A pending KeyboardInterrupt is
// consumed: the call returns normally with the status "interrupted".
#include <pybind11/pybind11.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>

namespace ccplan {

inline std::function<bool()> pythonInterrupt() {
  using Clock = std::chrono::steady_clock;
  struct State {
    std::atomic<Clock::rep> next{0};
    std::atomic<bool> hit{false};
  };
  auto state = std::make_shared<State>();
  return [state] {
    if (state->hit.load(std::memory_order_relaxed)) return true;
    const Clock::rep now = Clock::now().time_since_epoch().count();
    Clock::rep next = state->next.load(std::memory_order_relaxed);
    if (now < next || !state->next.compare_exchange_strong(
                          next, now + std::chrono::duration_cast<Clock::duration>(std::chrono::milliseconds(50)).count()))
      return false;
    pybind11::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) {
      PyErr_Clear();
      state->hit = true;
    }
    return state->hit.load();
  };
}

}  // namespace ccplan
