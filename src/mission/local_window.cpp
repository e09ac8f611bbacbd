#include "canopy/mission/local_window.hpp"

#include <algorithm>
#include <cmath>
#include <deque>

#include "canopy/core/error.hpp"

namespace canopy {

OccupancyGrid extract_window(const OccupancyGrid& known, const VecX& center, const VecX& size) {
  const int d = known.dim();
  if (center.size() != d || size.size() != d) throw InvalidArgument("extract_window: center/size of the wrong dimension");
  CellIndex lo{0, 0, 0}, n{1, 1, 1};
  VecX origin(d);
  for (int a = 0; a < d; ++a) {
    if (!(size[a] > 0)) throw InvalidArgument("extract_window: size must be positive");
    const double res = known.resolution();
    int l = static_cast<int>(std::floor((center[a] - size[a] / 2 - known.origin()[a]) / res));
    int h = static_cast<int>(std::ceil((center[a] + size[a] / 2 - known.origin()[a]) / res));
    l = std::clamp(l, 0, known.size()[a] - 1);
    h = std::clamp(h, l + 1, known.size()[a]);
    lo[a] = l;
    n[a] = h - l;
    origin[a] = known.origin()[a] + l * res;
  }
  OccupancyGrid w(d, origin, known.resolution(), n, Cell::unknown);
  w.policy() = known.policy();
  const auto& src = known.cells();
  auto& dst = w.cells();
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j) {
      const std::size_t from = known.linear({lo[0], lo[1] + j, lo[2] + k});
      const std::size_t to = w.linear({0, j, k});
      std::copy_n(src.begin() + static_cast<std::ptrdiff_t>(from), n[0], dst.begin() + static_cast<std::ptrdiff_t>(to));
    }
  return w;
}

namespace {

bool inside(const VecX& p, const VecX& lo, const VecX& hi) {
  for (int a = 0; a < p.size(); ++a)
    if (p[a] < lo[a] || p[a] > hi[a]) return false;
  return true;
}

}  // namespace

LocalGoal local_goal(const std::vector<VecX>& global_path, const VecX& mission_goal, const OccupancyGrid& map,
                     double margin, const OccupancyGrid* world) {
  LocalGoal out;
  const int d = map.dim();
  VecX lo = map.origin(), hi = map.upper();
  const double edge_tol = 1e-6 * map.resolution();
  for (int a = 0; a < d; ++a) {
    // A side on the world's edge keeps no margin (see the header).
    const bool lo_edge = world && lo[a] <= world->origin()[a] + edge_tol;
    const bool hi_edge = world && hi[a] >= world->upper()[a] - edge_tol;
    if (!lo_edge) lo[a] += margin;
    if (!hi_edge) hi[a] -= margin;
  }
  for (int a = 0; a < d; ++a)
    if (lo[a] > hi[a]) lo[a] = hi[a] = (map.origin()[a] + map.upper()[a]) / 2;
  std::vector<VecX> path = global_path;
  if (path.empty()) {
    path.push_back(VecX((lo + hi) / 2));
    path.push_back(mission_goal);
  }
  VecX target = path.back();
  out.mission_goal = true;
  // The local goal is where the path leaves the shrunk box after being in it. A stretch of
  // path outside the box before it first enters (the robot in the margin band at the edge
  // of the world, where the window is clipped) is skipped, not taken as the goal: clamping
  // the robot's own position into the box made the goal a step away from the robot, and the
  // robot held still there until the stuck timer.
  bool entered = inside(path.front(), lo, hi);
  for (std::size_t i = 1; i < path.size(); ++i) {
    const VecX a = path[i - 1], b = path[i];
    if (inside(b, lo, hi)) {
      entered = true;
      continue;
    }
    if (!entered) continue;  // still in the band before the box
    // a is inside (the previous end, or the robot): the last parameter still inside.
    double t_max = 1;
    for (int k = 0; k < d; ++k) {
      const double dk = b[k] - a[k];
      if (dk > 0) t_max = std::min(t_max, (hi[k] - a[k]) / dk);
      if (dk < 0) t_max = std::min(t_max, (lo[k] - a[k]) / dk);
    }
    target = a + std::clamp(t_max, 0.0, 1.0) * (b - a);
    out.mission_goal = false;
    const double len = (b - a).norm();
    out.tangent = len > 0 ? VecX((b - a) / len) : VecX::Zero(d);
    break;
  }
  if (out.mission_goal) {
    // The path ends in the box, or never enters it: head for its end, inside the window.
    out.mission_goal = inside(target, map.origin(), map.upper());
    target = target.cwiseMax(map.origin()).cwiseMin(map.upper());
  }
  out.position = target;
  if (out.tangent.size() != d) out.tangent = VecX::Zero(d);
  // Move to the nearest free cell when blocked.
  CellIndex c = map.cell_of(target);
  for (int a = 0; a < 3; ++a) c[a] = std::clamp(c[a], 0, map.size()[a] - 1);
  if (!map.blocked(c) && !map.blocked(target)) {
    out.found = true;
    return out;
  }
  std::vector<std::uint8_t> seen(map.num_cells(), 0);
  std::deque<CellIndex> q{c};
  seen[map.linear(c)] = 1;
  while (!q.empty()) {
    const CellIndex cur = q.front();
    q.pop_front();
    if (!map.blocked(cur)) {
      out.found = true;
      out.moved = true;
      out.position = map.cell_center(cur);
      return out;
    }
    for (int a = 0; a < d; ++a)
      for (int s : {-1, 1}) {
        CellIndex n = cur;
        n[a] += s;
        if (!map.in_bounds(n) || seen[map.linear(n)]) continue;
        seen[map.linear(n)] = 1;
        q.push_back(n);
      }
  }
  return out;
}

}  // namespace canopy
