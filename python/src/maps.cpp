// canopy.Map: an occupancy grid (2D or 3D) from a numpy array or a map file, with the optional
// start and goal the file names.
//
// Layout: the array is indexed [j, i] (2D, shape (ny, nx)) or [k, j, i] (3D, shape (nz, ny,
// nx)) for the cell i along x, j along y, k along z, so in C order x varies fastest — the
// order of the grid's own storage and of MPL files (index i + nx * (j + ny * k)). Cell (i, j, k)
// covers [origin + i * resolution, origin + (i + 1) * resolution) on each axis.
#include <fmt/format.h>

#include "bindings.hpp"
#include "canopy/core/error.hpp"
#include "canopy/experiments/runs.hpp"
#include "canopy/map/io.hpp"

namespace canopy::python {

namespace {

std::int8_t code_of(Cell c) {
  switch (c) {
    case Cell::free: return 0;
    case Cell::occupied: return 100;
    case Cell::unknown: return -1;
  }
  return -1;
}

std::string index_text(const CellIndex& c, int dim) {
  return dim == 2 ? fmt::format("[{}, {}]", c[1], c[0]) : fmt::format("[{}, {}, {}]", c[2], c[1], c[0]);
}

std::shared_ptr<MapData> from_array(const py::array& occupancy, double resolution, const py::object& origin,
                                    const py::object& start, const py::object& goal) {
  const int dim = static_cast<int>(occupancy.ndim());
  if (dim != 2 && dim != 3)
    throw InvalidArgument(fmt::format(
        "occupancy: expected a 2D array indexed [y, x] or a 3D one indexed [z, y, x], got {} dimensions", dim));
  const char kind = occupancy.dtype().kind();
  const bool boolean = kind == 'b';
  if (!boolean && kind != 'i' && kind != 'u')
    throw InvalidArgument(fmt::format(
        "occupancy: expected a bool array (True occupied) or an integer one (0 free, 100 occupied, -1 unknown), "
        "got dtype {}",
        py::str(occupancy.dtype()).cast<std::string>()));
  CellIndex size{1, 1, 1};
  for (int a = 0; a < dim; ++a) size[static_cast<std::size_t>(a)] = static_cast<int>(occupancy.shape(dim - 1 - a));
  const VecX o = origin.is_none() ? VecX(VecX::Zero(dim)) : position_from_numbers(required_numbers(origin, "origin"), dim, "origin");
  auto md = std::make_shared<MapData>();
  md->kind = "array";
  md->grid = OccupancyGrid(dim, o, resolution, size);
  // C order of [k, j, i] is the grid's x-fastest order: copy straight through.
  const auto values = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(occupancy);
  const std::int64_t* v = values.data();
  auto& cells = md->grid.cells();
  for (std::size_t n = 0; n < cells.size(); ++n) {
    Cell c;
    if (boolean) c = v[n] ? Cell::occupied : Cell::free;
    else if (v[n] == 0) c = Cell::free;
    else if (v[n] == 100) c = Cell::occupied;
    else if (v[n] == -1) c = Cell::unknown;
    else
      throw InvalidArgument(fmt::format("occupancy{}: value {} is not 0 (free), 100 (occupied) or -1 (unknown)",
                                        index_text(md->grid.unlinear(n), dim), v[n]));
    cells[n] = static_cast<std::uint8_t>(c);
  }
  if (auto s = numbers(start)) md->start = position_from_numbers(*s, dim, "start");
  if (auto g = numbers(goal)) md->goal = position_from_numbers(*g, dim, "goal");
  return md;
}

std::shared_ptr<MapData> load(const py::object& path, double world_resolution, const std::string& topic) {
  const std::string p = path_of(path);
  py::gil_scoped_release release;
  return std::make_shared<MapData>(load_map(p, MapReadOptions{world_resolution, topic}));
}

py::object optional_array(const std::optional<VecX>& v) { return v ? py::object(to_array(*v)) : py::none(); }

}  // namespace

void bind_maps(py::module_& m) {
  py::class_<MapData, std::shared_ptr<MapData>>(
      m, "Map",
      R"doc(An occupancy grid, 2D or 3D, with an optional start and goal.

Map(occupancy, resolution, origin=None, start=None, goal=None): occupancy is a numpy array
indexed [j, i] (2D: shape (ny, nx)) or [k, j, i] (3D: shape (nz, ny, nx)), i along x, so that in
C order x varies fastest, as in the grid and in MPL map files; any memory layout is accepted
and read by index. Values: bool (True occupied) or integers 0 free, 100 occupied, -1 unknown
(the MPL and ROS convention); anything else raises canopy.InvalidArgument (a ValueError).
resolution: cell size [m]; origin: the lower corner of cell (0, 0[, 0]) [m] (default zeros);
start, goal: positions [m] that plan() uses when it is given none.

Map.load(path) reads any map file canopy plan reads (MPL/JPS YAML, ROS map_server YAML, ROS
bag, canopy world).)doc")
      .def(py::init(&from_array), py::arg("occupancy"), py::arg("resolution"), py::arg("origin") = py::none(),
           py::arg("start") = py::none(), py::arg("goal") = py::none())
      .def_static("load", &load, py::arg("path"), py::arg("world_resolution") = 0.1, py::arg("topic") = "",
                  "Reads a map file (format told apart by content); canopy worlds are rasterised at "
                  "world_resolution [m]; from a ROS bag the map on `topic` (default: the first map message). "
                  "Raises canopy.FormatError (a ValueError) naming file, field and problem.")
      .def(
          "save",
          [](const MapData& md, const py::object& path) {
            const std::string p = path_of(path);
            py::gil_scoped_release release;
            write_mpl_yaml(md.grid, p, md.start, md.goal);
          },
          py::arg("path"), "Writes the map as an MPL/JPS YAML file (data x-fastest), with its start and goal.")
      .def_property_readonly("dim", [](const MapData& md) { return md.grid.dim(); })
      .def_property_readonly("resolution", [](const MapData& md) { return md.grid.resolution(); }, "cell size [m]")
      .def_property_readonly("origin", [](const MapData& md) { return to_array(md.grid.origin()); },
                             "lower corner of cell 0 [m]")
      .def_property_readonly("upper", [](const MapData& md) { return to_array(md.grid.upper()); },
                             "origin + size * resolution [m]")
      .def_property_readonly(
          "size",
          [](const MapData& md) {
            const auto& s = md.grid.size();
            return md.grid.dim() == 2 ? py::tuple(py::make_tuple(s[0], s[1])) : py::tuple(py::make_tuple(s[0], s[1], s[2]));
          },
          "cells per axis (nx, ny[, nz]); the array shape is this reversed")
      .def_property_readonly("start", [](const MapData& md) { return optional_array(md.start); }, "[m] or None")
      .def_property_readonly("goal", [](const MapData& md) { return optional_array(md.goal); }, "[m] or None")
      .def_property_readonly("kind", [](const MapData& md) { return md.kind; },
                             "'mpl' | 'map_server' | 'rosbag' | 'world' | 'array'")
      .def(
          "occupancy",
          [](const MapData& md) {
            const auto& g = md.grid;
            std::vector<py::ssize_t> shape;
            for (int a = g.dim() - 1; a >= 0; --a) shape.push_back(g.size()[static_cast<std::size_t>(a)]);
            py::array_t<std::int8_t> out(shape);
            std::int8_t* w = out.mutable_data();
            for (std::size_t n = 0; n < g.num_cells(); ++n) w[n] = code_of(static_cast<Cell>(g.cells()[n]));
            return out;
          },
          "The cells as an int8 array indexed [j, i] / [k, j, i] (C order, x fastest): 0 free, 100 occupied, -1 "
          "unknown.")
      .def(
          "cell_of",
          [](const MapData& md, const py::object& point) {
            const auto& g = md.grid;
            const CellIndex c = g.cell_of(position_from_numbers(required_numbers(point, "point"), g.dim(), "point"));
            return g.dim() == 2 ? py::tuple(py::make_tuple(c[0], c[1])) : py::tuple(py::make_tuple(c[0], c[1], c[2]));
          },
          py::arg("point"),
          "(i, j[, k]) of the cell holding the point [m] (may be outside the map); occupancy()[j, i] is its value")
      .def(
          "blocked",
          [](const MapData& md, const py::object& point) {
            return md.grid.blocked(position_from_numbers(required_numbers(point, "point"), md.grid.dim(), "point"));
          },
          py::arg("point"), "True when the point [m] is in an occupied or unknown cell, or outside the map")
      .def("__repr__", [](const MapData& md) {
        const auto& g = md.grid;
        return fmt::format("<canopy.Map {}D {}x{}{} cells at {:g} m, {}>", g.dim(), g.size()[0], g.size()[1],
                           g.dim() == 3 ? fmt::format("x{}", g.size()[2]) : "", g.resolution(), md.kind);
      });
}

}  // namespace canopy::python
