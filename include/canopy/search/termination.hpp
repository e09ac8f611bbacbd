#pragma once
/// @file The one termination condition every search polls (after OMPL's
/// PlannerTerminationCondition): cancellation, the expansion budget, the wall-clock deadline
/// and the deterministic work budget, checked in one place so that every planner stops for
/// the same reasons with the same messages.
#include <atomic>
#include <chrono>
#include <optional>

#include "canopy/search/planner.hpp"

namespace canopy {

class Termination {
 public:
  struct Stop {
    PlanStatus status;
    const char* message;
  };

  /// Starts the clock now.
  Termination(const Budget& budget, const std::atomic<bool>* cancel)
      : budget_(budget), cancel_(cancel), t0_(std::chrono::steady_clock::now()) {}

  /// Why the search must stop before its next expansion (cancel, expansions, deadline, work),
  /// or nothing.
  std::optional<Stop> poll(const PlanStats& s) const {
    if (cancelled()) return Stop{PlanStatus::cancelled, "cancelled"};
    if (s.expansions >= budget_.expansions) return Stop{PlanStatus::budget_exhausted, "expansion budget exhausted"};
    if (deadline_passed()) return Stop{PlanStatus::budget_exhausted, "wall-clock budget exhausted"};
    if (work_exhausted(s)) return Stop{PlanStatus::budget_exhausted, "work budget exhausted"};
    return std::nullopt;
  }
  /// The work of `s` is above the work budget.
  bool work_exhausted(const PlanStats& s) const { return work_units(s, budget_.work_model) > budget_.work_units; }
  /// Work units left before the budget is exhausted (may be +inf).
  double work_left(const PlanStats& s) const { return budget_.work_units - work_units(s, budget_.work_model); }
  bool cancelled() const { return cancel_ != nullptr && cancel_->load(std::memory_order_relaxed); }
  bool deadline_passed() const { return budget_.wall_ms < kInf && elapsed_ms() > budget_.wall_ms; }
  /// Cancelled or past the deadline: what an interruptible step (the start connection) polls.
  bool interrupted() const { return cancelled() || deadline_passed(); }
  double elapsed_ms() const {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0_).count();
  }
  std::chrono::steady_clock::time_point start() const { return t0_; }
  const Budget& budget() const { return budget_; }

  static constexpr Stop kWorkExhausted{PlanStatus::budget_exhausted, "work budget exhausted"};

 private:
  Budget budget_;
  const std::atomic<bool>* cancel_;
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace canopy
