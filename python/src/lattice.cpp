// canopy.Lattice: a minimum-dispersion family, built from a config or loaded from a file.
#include <fmt/format.h>

#include "bindings.hpp"
#include "canopy/core/error.hpp"
#include "canopy/experiments/lattice_info.hpp"
#include "canopy/lattice/builder.hpp"
#include "canopy/lattice/config.hpp"
#include "canopy/lattice/io.hpp"

#ifndef CANOPY_VERSION
#define CANOPY_VERSION "0"
#endif

namespace canopy::python {

namespace {

std::shared_ptr<Lattice> build(const py::object& config) {
  BuildConfig cfg;
  if (py::isinstance<py::dict>(config)) {
    // A dict holds the config file's keys; its JSON text is YAML (flow style).
    const std::string text = py::module_::import("json").attr("dumps")(config).cast<std::string>();
    cfg = parse_build_config(text, "<dict>");
  } else {
    cfg = read_build_config(path_of(config));
  }
  cfg.params.software_version = CANOPY_VERSION;  // as `canopy lattice build` records it
  py::gil_scoped_release release;
  return std::make_shared<Lattice>(build_lattice(cfg));
}

std::shared_ptr<Lattice> load(const py::object& path) {
  const std::string p = path_of(path);
  py::gil_scoped_release release;
  return std::make_shared<Lattice>(read_lattice(p));
}

}  // namespace

void bind_lattice(py::module_& m) {
  py::class_<Lattice, std::shared_ptr<Lattice>>(
      m, "Lattice",
      "A nested minimum-dispersion family (canopy lattice build / info): vertices in greedy order, the dispersion "
      "after each, the edges every member needs. Immutable; share it between plans.")
      .def_static("build", &build, py::arg("config"),
                  R"doc(Builds a family from a lattice build config (docs/formats.md): a path to the YAML file, or a
dict with the same keys, e.g. {"dim": 2, "order": 3, "vmax": 3, "amax": 3, "rho": 10, "pmax": 2,
"samples": 1000, "seed": 7, "max_vertices": 64, "family": [8, 16, 32, 64]}. Deterministic:
the same config gives the same file as `canopy lattice build`. Uses every core; the GIL is
released. Raises canopy.FormatError (a ValueError) naming the field.)doc")
      .def_static("load", &load, py::arg("path"),
                  "Reads a lattice file (canopy's binary file or the authors' JSON, told apart by content). Raises "
                  "canopy.FormatError (a ValueError) for a missing, corrupt or incompatible file.")
      .def(
          "save",
          [](const Lattice& lat, const py::object& path) {
            const std::string p = path_of(path);
            py::gil_scoped_release release;
            write_lattice(lat, p);
          },
          py::arg("path"), "Writes canopy's lattice file (as `canopy lattice build -o` does).")
      .def(
          "info", [](const Lattice& lat) { return json_loads(lattice_info_json(lat).dump()); },
          "The dict `canopy lattice info --json` prints: params, dispersion list, family, edge counts (infinite "
          "values are None).")
      .def_property_readonly("dim", [](const Lattice& l) { return l.params.dynamics.dim; })
      .def_property_readonly("order", [](const Lattice& l) { return l.params.dynamics.order; },
                             "q: 3 = (p, v, a) with jerk input, 2 = (p, v)")
      .def_property_readonly("rho", [](const Lattice& l) { return l.params.rho; }, "time weight [cost units / s]")
      .def_property_readonly(
          "limits",
          [](const Lattice& l) {
            const auto& x = l.params.dynamics.limits;
            py::dict d;
            d["vmax"] = x.vmax;
            d["amax"] = x.amax;
            d["jmax"] = x.jmax;
            return d;
          },
          "per-axis limits {vmax [m/s], amax [m/s^2], jmax [m/s^3]} (inf: unbounded)")
      .def_property_readonly("family", [](const Lattice& l) { return l.family; },
                             "vertex counts of the members planners use (ascending)")
      .def_property_readonly("default_member", &Lattice::default_member,
                             "the member plan() searches without vertices= or dispersion= (the middle one)")
      .def("__len__", [](const Lattice& l) { return l.vertices.size(); }, "number of vertices")
      .def(
          "dispersion",
          [](const Lattice& l, std::size_t k) {
            if (k < 1 || k > l.dispersion_list.size())
              throw InvalidArgument(fmt::format("vertices {} is outside 1..{}", k, l.dispersion_list.size()));
            return l.dispersion(k);
          },
          py::arg("vertices"), "dispersion of the member with this many vertices [cost units] (inf while infinite)")
      .def("vertices_for_dispersion", &Lattice::vertices_for_dispersion, py::arg("dispersion"),
           "the fewest vertices whose dispersion is <= the target [cost units], None when no member is")
      .def_property_readonly(
          "vertices",
          [](const Lattice& l) {
            const int d = l.params.dynamics.dim, q = l.params.dynamics.order;
            py::array_t<double> a({static_cast<py::ssize_t>(l.vertices.size()), static_cast<py::ssize_t>(q),
                                   static_cast<py::ssize_t>(d)});
            auto w = a.mutable_unchecked<3>();
            for (std::size_t i = 0; i < l.vertices.size(); ++i)
              for (int k = 0; k < q; ++k)
                for (int ax = 0; ax < d; ++ax) w(static_cast<py::ssize_t>(i), k, ax) = l.vertices[i](k, ax);
            return a;
          },
          "(n, order, dim) array: vertex i's derivative k (0 position [m], 1 velocity [m/s], 2 acceleration "
          "[m/s^2]) in greedy order; vertex 0 is the zero state")
      .def("__repr__", [](const Lattice& l) {
        return fmt::format("<canopy.Lattice {}D q={} {} vertices {} edges>", l.params.dynamics.dim,
                           l.params.dynamics.order, l.vertices.size(), l.edges.size());
      });
}

}  // namespace canopy::python
