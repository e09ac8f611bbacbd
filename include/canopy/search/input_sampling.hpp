#pragma once
/// @file The uniform input-sampling motion-primitive planner of Liu et al. 2017 (the
/// baseline): constant inputs (acceleration for q = 2, jerk for q = 3) from a per-axis grid
/// {-u_max, ..., u_max} of 2n+1 levels, each held for dt; primitive cost rho*dt + |u|^2 dt;
/// a primitive is kept only when its exact per-axis extrema respect the limits; reached
/// states are de-duplicated on a grid of stated resolution; A* with the same heuristic,
/// collision checker, goal test and budget as the lattice planner.
///
/// Defaults (docs/results.md): jerk inputs, u_max = 2 m/s^3, one level each side (3 per axis,
/// 9 inputs in 2D), dt = 1 s — the choice of the flight stack built on Liu et al.'s library —
/// with states de-duplicated at 0.1 m, 0.1 m/s and 0.1 m/s^2 (finer than the 1/3 m, 1 m/s and
/// 2 m/s^2 spacing those inputs reach from a state at rest, so no reachable state is lost).
#include <string>
#include <vector>

#include "canopy/bvp/bvp.hpp"
#include "canopy/search/collision.hpp"
#include "canopy/search/heuristic.hpp"
#include "canopy/search/planner.hpp"
#include "canopy/search/workspace.hpp"

namespace canopy {

enum class ControlKind : std::uint8_t { acc, jerk };
const char* to_string(ControlKind c);
/// "acc" | "jerk"; throws InvalidArgument otherwise.
ControlKind parse_control_kind(const std::string& s);

struct InputSamplingOptions {
  int dim = 2;                       ///< 2 or 3
  Limits limits;                     ///< vmax, amax (and jmax for jerk inputs)
  double rho = 10.0;                 ///< time weight (cost units per second)
  ControlKind control = ControlKind::jerk;  ///< acc: state (p, v), q = 2; jerk: (p, v, a), q = 3
  double u_max = 2.0;                ///< largest input per axis [m/s^2 or m/s^3]
  int levels = 1;                    ///< n: 2n+1 input levels per axis
  double dt = 1.0;                   ///< duration of every primitive [s]
  double position_resolution = 0.1;  ///< de-duplication grid [m]
  double velocity_resolution = 0.1;  ///< [m/s]
  double acceleration_resolution = 0.1;  ///< [m/s^2] (jerk inputs only)
  double epsilon = 1.0;              ///< weighted A*
  HeuristicKind heuristic = HeuristicKind::min_time;
  CollisionOptions collision;
  double max_duration = 20.0;        ///< of the optional exact final BVP segment
  bool record_visited = false;
  /// Throws InvalidArgument naming the bad field (also u_max above the input's limit).
  void validate() const;
  /// Dynamics of the plans: d, q (2 for acc, 3 for jerk) and limits.
  Dynamics dynamics() const;
};

class InputSamplingPlanner final : public Planner {
 public:
  explicit InputSamplingPlanner(InputSamplingOptions options);

  PlanResult plan(const PlanRequest& request) override;
  std::string name() const override { return "input-sampling"; }
  const Dynamics& dynamics() const override { return dyn_; }
  double rho() const override { return opt_.rho; }

  const InputSamplingOptions& options() const { return opt_; }
  /// Number of inputs (2n+1)^d.
  std::size_t num_inputs() const { return inputs_.size(); }
  const std::vector<VecX>& visited() const { return visited_; }

 private:
  struct Node {
    State state;
    double g = kInf;
    double h = 0;
    std::uint32_t parent = KeyIndex::kNone;
    std::uint32_t input = KeyIndex::kNone;  ///< index into inputs_, or kFinal for the exact final BVP
    bool closed = false;
  };
  SearchKey key_of(const State& s) const;
  /// The primitive of input u from s; false when it breaks a limit. speed: bound on |p'|.
  bool primitive(const State& s, const VecX& u, PolySegment& seg, double& speed) const;

  InputSamplingOptions opt_;
  Dynamics dyn_;
  BvpSolver solver_;
  std::vector<VecX> inputs_;
  std::vector<double> input_cost_;

  KeyIndex index_;
  OpenList open_;
  std::vector<Node> nodes_;
  std::vector<VecX> visited_;
};

}  // namespace canopy
