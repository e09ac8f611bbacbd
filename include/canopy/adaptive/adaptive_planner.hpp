#pragma once
/// @file The adaptive-dispersion planner: one or more families of lattice graphs (loaded
/// once, shared) behind the planner interface, each member searched by its own planner (a
/// LatticePlanner with its reusable workspace). After every plan the AdaptiveController
/// (policy.hpp) sees the outcome and may switch member or family; the next query then runs
/// on the new graph from the request's start state, connected to that graph by online BVPs
/// — no vertex index ever crosses from one graph to another.
///
/// Planning time seen by the policy: with a work budget in the request, the query's work in
/// milliseconds under the request's WorkModel (deterministic) against that budget; otherwise
/// the measured wall time against the request's wall-clock budget.
#include <memory>
#include <string>
#include <vector>

#include "canopy/adaptive/policy.hpp"
#include "canopy/lattice/graph.hpp"
#include "canopy/lattice/lattice.hpp"
#include "canopy/search/lattice_planner.hpp"
#include "canopy/search/planner.hpp"

namespace canopy {

struct AdaptivePlannerOptions {
  AdaptiveParams params;
  LatticePlannerOptions lattice;  ///< options of every member's LatticePlanner
  int start_level = -1;           ///< level in family 0 to start at (-1: the middle member)
};

class AdaptivePlanner final : public Planner {
 public:
  /// One member of a family: its planner and what the log shows of it.
  struct Member {
    std::unique_ptr<Planner> planner;
    double dispersion = kInf;
    std::size_t vertices = 0;
  };
  struct Family {
    std::string name;
    std::vector<Member> members;  ///< any order: sorted by dispersion, highest first
  };

  /// Families ordered by speed (vmax of their dynamics, fastest first after sorting); members
  /// of one family must share d, q and limits. Throws InvalidArgument otherwise.
  AdaptivePlanner(std::vector<Family> families, AdaptivePlannerOptions options = {});

  /// Families of lattice graphs; each member gets a LatticePlanner with options.lattice.
  static AdaptivePlanner from_graphs(const std::vector<std::pair<std::string, std::vector<LatticeGraphPtr>>>& families,
                                     AdaptivePlannerOptions options = {});
  /// The members listed in each lattice's `family` (or its default member when empty); the
  /// densest member of a reduced lattice falls back to its full edge set (make_family).
  static AdaptivePlanner from_lattices(const std::vector<std::pair<std::string, const Lattice*>>& lattices,
                                       AdaptivePlannerOptions options = {});

  PlanResult plan(const PlanRequest& request) override;
  std::string name() const override { return "adaptive"; }
  PlannerTelemetry telemetry() const override;
  std::vector<PlannerSwitch> switches() const override;
  /// no_progress moves to the next slower family, or one member denser without one
  /// (AdaptiveController::no_progress).
  void on_flight_event(FlightEvent e) override;
  const Dynamics& dynamics() const override { return current().planner->dynamics(); }
  double rho() const override { return current().planner->rho(); }

  int family() const { return controller_.family(); }
  int level() const { return controller_.level(); }
  const Family& family_at(int f) const { return families_.at(f); }
  int num_families() const { return static_cast<int>(families_.size()); }
  /// Dispersion and vertex count of the member the next query uses.
  double dispersion() const { return current().dispersion; }
  std::size_t vertices() const { return current().vertices; }
  const std::string& family_name() const { return families_[controller_.family()].name; }
  const AdaptiveController& controller() const { return controller_; }
  /// The decision taken after the last plan (trigger none when nothing fired).
  const AdaptiveDecision& last_decision() const { return last_; }
  /// The outcome the policy saw for the last plan.
  const PlanOutcome& last_outcome() const { return outcome_; }

 private:
  const Member& current() const { return families_[controller_.family()].members[controller_.level()]; }
  static AdaptiveController make_controller(const std::vector<Family>& families, const AdaptivePlannerOptions& o);
  /// Lattice planners of one family's graphs; the last (densest) gets `densest_fallback`
  /// (LatticePlanner::set_fallback) when it is set.
  static Family make_family(const std::string& name, const std::vector<LatticeGraphPtr>& graphs,
                            const LatticeGraphPtr& densest_fallback, const AdaptivePlannerOptions& options);

  std::vector<Family> families_;
  AdaptivePlannerOptions opt_;
  AdaptiveController controller_;
  AdaptiveDecision last_;
  PlanOutcome outcome_;
};

}  // namespace canopy
