#pragma once
/// @file The one way from a planner specification (the mission file's) to a planner: the CLI,
/// the experiment suites, the Python module and the ROS node all build their planners here, so
/// no two of them can fly different baselines or differently configured lattice planners.
#include <memory>
#include <string>

#include "canopy/experiments/lattice_provider.hpp"
#include "canopy/search/input_sampling.hpp"
#include "canopy/search/lattice_planner.hpp"
#include "canopy/sim/mission_file.hpp"

namespace canopy {

/// The options of every lattice planner of `spec` (its collision-check mode).
LatticePlannerOptions lattice_planner_options(const PlannerSpec& spec);

/// The input-sampling baseline of `spec`: baseline_options() at the dynamics and rho of the
/// spec's first lattice (the limits every planner of a comparison shares).
InputSamplingOptions baseline_planner_options(const PlannerSpec& spec, LatticeProvider& lattices);

/// The planner of `spec`, its lattices from `lattices` (graphs shared):
/// - adaptive: one family per lattice (named by the file stem), each with the lattice's
///   `family` members (or its default member), searched by LatticePlanners;
/// - lattice: the member with spec.vertices vertices (0: the lattice's default member) of the
///   first lattice;
/// - input-sampling: the baseline of baseline_planner_options().
/// Throws FormatError / InvalidArgument naming the problem (no lattice, a member out of range,
/// lattices of different dimensions).
std::unique_ptr<Planner> make_planner(const PlannerSpec& spec, LatticeProvider& lattices);

/// The dynamics (d, q, limits) of the lattice at `path`: read from a build config without
/// building it (so a mismatch is reported before a long build), else from the lattice file.
Dynamics lattice_dynamics(const std::string& path, LatticeProvider& lattices);

/// Throws FormatError naming the lattice when the planner of `spec` plans in another dimension
/// than `dim` (e.g. "lattice is 2D but the world is 3D"); checked from build configs before
/// anything is built.
void check_planner_dimension(const PlannerSpec& spec, LatticeProvider& lattices, int dim);

}  // namespace canopy
