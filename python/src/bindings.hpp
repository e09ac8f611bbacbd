#pragma once
// Shared pieces of the canopy Python module (python/src/*.cpp): conversions between numpy and
// canopy's types, and the binders of each part. The module only converts and calls the library
// (docs/architecture.md, "Python module"); every check and message is the library's.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>
#include <vector>

#include "canopy/core/state.hpp"
#include "canopy/core/trajectory.hpp"
#include "canopy/experiments/lattice_provider.hpp"

namespace canopy::python {

namespace py = pybind11;

/// The numbers of a Python sequence or numpy array (any shape, flattened in C order);
/// std::nullopt for None.
std::optional<std::vector<double>> numbers(const py::object& o);
/// The same for an argument that must be given: InvalidArgument "WHAT: expected numbers, got None".
std::vector<double> required_numbers(const py::object& o, const std::string& what);
/// A (n,) float64 array.
py::array_t<double> to_array(const VecX& v);
/// A (rows, d) float64 array of positions (d = `dim` when rows is 0).
py::array_t<double> to_array(const std::vector<VecX>& rows, int dim);
/// {"t": (n,), "position", "velocity", "acceleration": (n, d)} at t = 0, dt, 2 dt, ... and at
/// the end; InvalidArgument for dt <= 0.
py::dict sample_trajectory(const Trajectory& trajectory, int dim, double dt);
/// A file path from str or os.PathLike.
std::string path_of(const py::object& o);
/// The module's lattice provider: lattice files loaded once, build configs built once and
/// cached in default_lattice_cache_dir(); shared by every plan and flight of the process.
LatticeProvider& lattice_provider();
/// json.loads(text).
py::object json_loads(const std::string& text);

void bind_errors(py::module_& m);
void bind_trajectories(py::module_& m);
void bind_bvp(py::module_& m);
void bind_lattice(py::module_& m);
void bind_maps(py::module_& m);
void bind_runs(py::module_& m);

}  // namespace canopy::python
