// The canopy Python module (_canopy, imported by the canopy package): errors, helpers,
// polynomial segments and the BVP. Lattices, maps and runs are bound in their own files.
#include <cmath>
#include <fmt/format.h>

#include "bindings.hpp"
#include "canopy/bvp/bvp.hpp"
#include "canopy/core/error.hpp"
#include "canopy/core/polynomial.hpp"
#include "canopy/experiments/data.hpp"
#include "canopy/experiments/runs.hpp"

#ifndef CANOPY_VERSION
#define CANOPY_VERSION "0"
#endif

namespace canopy::python {

std::optional<std::vector<double>> numbers(const py::object& o) {
  if (o.is_none()) return std::nullopt;
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(o);
  if (!a) throw InvalidArgument(fmt::format("expected numbers, got {}", py::str(py::type::of(o)).cast<std::string>()));
  return std::vector<double>(a.data(), a.data() + a.size());
}

std::vector<double> required_numbers(const py::object& o, const std::string& what) {
  auto v = numbers(o);
  if (!v) throw InvalidArgument(fmt::format("{}: expected numbers, got None", what));
  return *v;
}

py::array_t<double> to_array(const VecX& v) {
  py::array_t<double> a(v.size());
  auto w = a.mutable_unchecked<1>();
  for (int i = 0; i < v.size(); ++i) w(i) = v[i];
  return a;
}

py::array_t<double> to_array(const std::vector<VecX>& rows, int dim) {
  const int d = rows.empty() ? dim : static_cast<int>(rows.front().size());
  py::array_t<double> a({static_cast<py::ssize_t>(rows.size()), static_cast<py::ssize_t>(d)});
  auto w = a.mutable_unchecked<2>();
  for (std::size_t r = 0; r < rows.size(); ++r)
    for (int i = 0; i < d; ++i) w(static_cast<py::ssize_t>(r), i) = rows[r][i];
  return a;
}

py::dict sample_trajectory(const Trajectory& traj, int dim, double dt) {
  if (!(dt > 0) || !std::isfinite(dt)) throw InvalidArgument(fmt::format("dt must be positive and finite, got {}", dt));
  std::vector<double> times;
  if (!traj.empty()) {
    const double T = traj.duration();
    const auto n = static_cast<std::size_t>(std::floor(T / dt + 1e-9));
    for (std::size_t i = 0; i <= n; ++i) times.push_back(std::min(T, static_cast<double>(i) * dt));
    if (T - times.back() > 1e-9 * std::max(1.0, T)) times.push_back(T);
  }
  const int d = traj.empty() ? dim : traj.dim();
  const auto rows = static_cast<py::ssize_t>(times.size());
  py::array_t<double> t(rows);
  py::array_t<double> p({rows, static_cast<py::ssize_t>(d)}), v({rows, static_cast<py::ssize_t>(d)}),
      a({rows, static_cast<py::ssize_t>(d)});
  auto tw = t.mutable_unchecked<1>();
  auto pw = p.mutable_unchecked<2>(), vw = v.mutable_unchecked<2>(), aw = a.mutable_unchecked<2>();
  for (py::ssize_t r = 0; r < rows; ++r) {
    const double tr = times[static_cast<std::size_t>(r)];
    tw(r) = tr;
    const VecX x = traj.eval(0, tr), xd = traj.eval(1, tr), xdd = traj.eval(2, tr);
    for (int i = 0; i < d; ++i) {
      pw(r, i) = x[i];
      vw(r, i) = xd[i];
      aw(r, i) = xdd[i];
    }
  }
  py::dict out;
  out["t"] = t;
  out["position"] = p;
  out["velocity"] = v;
  out["acceleration"] = a;
  return out;
}

std::string path_of(const py::object& o) {
  return py::module_::import("os").attr("fspath")(o).cast<std::string>();
}

LatticeProvider& lattice_provider() {
  static LatticeProvider provider;
  return provider;
}

py::object json_loads(const std::string& text) { return py::module_::import("json").attr("loads")(text); }

namespace {

// The Python classes of canopy's errors (created once, kept for the life of the process).
PyObject* g_error = nullptr;
PyObject* g_invalid_argument = nullptr;
PyObject* g_format_error = nullptr;

PyObject* new_exception(py::module_& m, const char* name, PyObject* bases, const char* doc) {
  PyObject* cls = PyErr_NewExceptionWithDoc(fmt::format("canopy.{}", name).c_str(), doc, bases, nullptr);
  if (!cls) throw py::error_already_set();
  m.attr(name) = py::handle(cls);
  return cls;
}

}  // namespace

void bind_errors(py::module_& m) {
  g_error = new_exception(m, "Error", PyExc_RuntimeError,
                          "Base of canopy's errors (a RuntimeError); raised as such for failures that are not bad "
                          "input, e.g. a file that cannot be written.");
  const py::tuple value_bases = py::make_tuple(py::handle(g_error), py::handle(PyExc_ValueError));
  g_invalid_argument = new_exception(m, "InvalidArgument", value_bases.ptr(),
                                     "A value outside its domain (canopy::InvalidArgument); a canopy.Error and a "
                                     "ValueError. The message is the CLI's (docs/errors.md).");
  g_format_error = new_exception(m, "FormatError", value_bases.ptr(),
                                 "A file or config that cannot be read (canopy::FormatError), message "
                                 "'FILE: FIELD: PROBLEM'; a canopy.Error and a ValueError, with attributes file, "
                                 "field and problem.");
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const FormatError& e) {
      py::object err = py::reinterpret_borrow<py::object>(g_format_error)(e.what());
      err.attr("file") = e.file();
      err.attr("field") = e.field();
      err.attr("problem") = e.problem();
      PyErr_SetObject(g_format_error, err.ptr());
    } catch (const InvalidArgument& e) {
      PyErr_SetString(g_invalid_argument, e.what());
    } catch (const Error& e) {
      PyErr_SetString(g_error, e.what());
    }
  });
}

void bind_trajectories(py::module_& m) {
  py::class_<PolySegment>(m, "Segment",
                          "One polynomial segment of a trajectory: per axis, ascending powers of the local time "
                          "t in [0, duration] [s], world frame (PLAN.json's segments).")
      .def_property_readonly("duration", &PolySegment::duration, "duration [s]")
      .def_property_readonly("dim", &PolySegment::dim)
      .def_property_readonly(
          "coefficients",
          [](const PolySegment& s) {
            py::array_t<double> c({s.dim(), s.num_coeffs()});
            auto w = c.mutable_unchecked<2>();
            for (int i = 0; i < s.dim(); ++i)
              for (int k = 0; k < s.num_coeffs(); ++k) w(i, k) = s.coeff(i, k);
            return c;
          },
          "(dim, n) array: row i holds axis i's coefficients of t^0 .. t^(n-1) [m / s^k]")
      .def(
          "eval", [](const PolySegment& s, double t, int derivative) { return to_array(s.eval(derivative, t)); },
          py::arg("t"), py::arg("derivative") = 0,
          "derivative k (0 position [m], 1 velocity [m/s], 2 acceleration [m/s^2], ...) at local time t [s]")
      .def(
          "sample",
          [](const PolySegment& s, double dt) { return sample_trajectory(Trajectory({s}), s.dim(), dt); },
          py::arg("dt"), "like Plan.sample: numpy arrays t [s], position, velocity, acceleration every dt [s]")
      .def("__repr__", [](const PolySegment& s) {
        return fmt::format("<canopy.Segment dim={} duration={:.6g} s>", s.dim(), s.duration());
      });
}

namespace {

struct BvpSolution {
  BvpResult result;
  BvpResult unconstrained;
  double lower_bound = 0;
  std::optional<PolySegment> segment;
};

}  // namespace

void bind_bvp(py::module_& m) {
  py::module_ b = m.def_submodule("bvp", "The optimal boundary value problem (canopy bvp): min rho*T + integral |u|^2 "
                                         "dt between two states, within per-axis limits.");
  py::class_<BvpSolution>(b, "Solution", "A BVP's answer (canopy bvp --json)")
      .def_property_readonly("status", [](const BvpSolution& s) { return std::string(to_string(s.result.status)); },
                             "'ok' | 'infeasible' | 'invalid'")
      .def_property_readonly("ok", [](const BvpSolution& s) { return s.result.ok(); })
      .def_property_readonly("cost", [](const BvpSolution& s) { return s.result.cost; },
                             "rho * T + effort [cost units]; inf unless ok")
      .def_property_readonly("duration", [](const BvpSolution& s) { return s.result.duration; }, "T [s]; inf unless ok")
      .def_property_readonly("effort", [](const BvpSolution& s) { return s.result.effort; },
                             "integral of |u|^2 dt (u: jerk [m/s^3] for order 3, acceleration for order 2)")
      .def_property_readonly("unconstrained_cost", [](const BvpSolution& s) { return s.unconstrained.cost; },
                             "cost without the limits [cost units]")
      .def_property_readonly("unconstrained_duration", [](const BvpSolution& s) { return s.unconstrained.duration; },
                             "[s]")
      .def_property_readonly("lower_bound", [](const BvpSolution& s) { return s.lower_bound; },
                             "the solver's cheap lower bound of the cost [cost units]")
      .def_property_readonly("segment", [](const BvpSolution& s) { return s.segment; },
                             "the primitive (a Segment), None unless ok")
      .def("__repr__", [](const BvpSolution& s) {
        return fmt::format("<canopy.bvp.Solution {} cost={:.6g} duration={:.6g} s>", to_string(s.result.status),
                           s.result.cost, s.result.duration);
      });
  b.def(
      "solve",
      [](const py::object& start, const py::object& end, int dim, int order, double vmax, double amax, double jmax,
         double rho, double max_duration) {
        Dynamics dyn;
        dyn.dim = dim;
        dyn.order = order;
        dyn.limits = Limits{vmax, amax, jmax};
        dyn.validate();
        const BvpSolver solver(dyn, BvpOptions{rho, max_duration});
        const State from = state_from_numbers(required_numbers(start, "--from"), dim, order, "--from");
        const State to = state_from_numbers(required_numbers(end, "--to"), dim, order, "--to");
        for (const auto& [s, name] : {std::pair{&from, "--from"}, std::pair{&to, "--to"}}) {
          const std::string why = dyn.why_not(*s);
          if (!why.empty()) throw InvalidArgument(fmt::format("{}: {}", name, why));
        }
        BvpSolution out;
        PolySegment seg;
        out.result = solver.solve(from, to, seg);
        out.unconstrained = solver.solve_unconstrained(from, to);
        out.lower_bound = solver.lower_bound(from, to);
        if (out.result.ok()) out.segment = seg;
        return out;
      },
      py::arg("start"), py::arg("end"), py::kw_only(), py::arg("dim") = 2, py::arg("order") = 3, py::arg("vmax") = 5.0,
      py::arg("amax") = 3.0, py::arg("jmax") = kInf, py::arg("rho") = 10.0, py::arg("max_duration") = 20.0,
      R"doc(The cheapest primitive from `start` to `end` within the limits (canopy bvp).

start, end: numbers laid out as `canopy bvp --from/--to`: dim positions [m], then optionally
    dim velocities [m/s], then (order 3) dim accelerations [m/s^2]; what is left out is 0.
dim: 2 or 3.  order: 3 = (p, v, a) with jerk input, 2 = (p, v) with acceleration input.
vmax, amax, jmax: per-axis limits [m/s, m/s^2, m/s^3] (inf: unbounded).
rho: weight of time against effort [cost units / s].  max_duration: longest primitive [s].
Raises canopy.InvalidArgument (a ValueError) with the CLI's messages ("--from: ...").)doc");
}

}  // namespace canopy::python

PYBIND11_MODULE(_canopy, m) {
  namespace cp = canopy::python;
  m.doc() = "canopy's C++ library (the canopy package re-exports it; see help(canopy))";
  m.attr("__version__") = CANOPY_VERSION;
  cp::bind_errors(m);
  cp::bind_trajectories(m);
  cp::bind_bvp(m);
  cp::bind_lattice(m);
  cp::bind_maps(m);
  cp::bind_runs(m);
  m.def("_data_directory", [] { return canopy::data_directory().string(); },
        "canopy's data directory as the C++ library finds it ($CANOPY_DATA_DIR, beside the executable, or the "
        "working directory upwards)");
  m.def("lattice_cache_dir", [] { return cp::lattice_provider().cache_dir(); },
        "where build configs passed to plan() and fly() are built once and cached ($CANOPY_CACHE_DIR, "
        "$XDG_CACHE_HOME/canopy or ~/.cache/canopy)");
}
