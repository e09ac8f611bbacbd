#include "canopy/search/cost_to_go.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <queue>
#include <fmt/format.h>
#include <tbb/parallel_for.h>

namespace canopy {

namespace {

/// A float that never exceeds x (the table stores lower bounds).
float round_down(double x) {
  if (!std::isfinite(x)) return x > 0 ? std::numeric_limits<float>::infinity() : -std::numeric_limits<float>::infinity();
  float f = static_cast<float>(x);
  if (static_cast<double>(f) > x) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}

struct ReverseEdge {
  std::uint32_t from = 0;
  std::array<int, 3> tile{0, 0, 0};  ///< the edge's tile offset (from tile 0 to `tile`)
  double cost = 0;
};

using Item = std::pair<double, std::uint32_t>;
using MinHeap = std::priority_queue<Item, std::vector<Item>, std::greater<>>;
constexpr std::uint32_t kNone32 = 0xffffffffu;

}  // namespace

void CostToGoOptions::validate() const {
  if (!(tolerance > 0) || !std::isfinite(tolerance))
    throw InvalidArgument(fmt::format("cost-to-go table: tolerance must be finite and > 0, got {}", tolerance));
  if (cells_per_tile < 1 || cells_per_tile > 64)
    throw InvalidArgument(fmt::format("cost-to-go table: cells_per_tile must be in 1..64, got {}", cells_per_tile));
  if (radius_tiles < 0 || radius_tiles > 32)
    throw InvalidArgument(fmt::format("cost-to-go table: radius_tiles must be in 0..32, got {}", radius_tiles));
  if (!(cost_limit >= 0) || !std::isfinite(cost_limit))
    throw InvalidArgument(fmt::format("cost-to-go table: cost_limit must be finite and >= 0, got {}", cost_limit));
  if (directions < 4 || directions > 256)
    throw InvalidArgument(fmt::format("cost-to-go table: directions must be in 4..256, got {}", directions));
}

CostToGoTable::CostToGoTable(const LatticeGraph& g, CostToGoOptions options) : opt_(options) {
  const auto t0 = std::chrono::steady_clock::now();
  opt_.validate();
  if (!g.params().tiled) throw InvalidArgument("cost-to-go table: the lattice is not tiled");
  dim_ = g.dim();
  if (dim_ != 2 && dim_ != 3) throw InvalidArgument(fmt::format("cost-to-go table: {}D lattices are not supported", dim_));
  n_ = g.num_vertices();
  period_ = 2 * g.params().pmax;
  const int d = dim_;
  const double P = period_;
  // The goal states (within tolerance of a goal in [0, P]^d) must lie in the table.
  const int need = static_cast<int>(std::ceil(opt_.tolerance / P + 1.5));
  if (opt_.radius_tiles == 0)
    opt_.radius_tiles = d == 2 ? std::max(need, static_cast<int>(std::lround(32.0 / P))) : need;
  if (opt_.radius_tiles < need)
    throw InvalidArgument(fmt::format("cost-to-go table: radius_tiles {} is too small for tolerance {} m and {} m tiles "
                                      "(the goal's states must lie in the table: at least {})",
                                      opt_.radius_tiles, opt_.tolerance, P, need));
  side_ = 2 * opt_.radius_tiles + 1;
  tiles_ = static_cast<std::size_t>(std::pow(side_, d));
  cells_ = static_cast<std::size_t>(std::pow(opt_.cells_per_tile, d));

  vpos_.resize(n_);
  for (std::uint32_t j = 0; j < n_; ++j) {
    vpos_[j] = {0, 0, 0};
    for (int a = 0; a < d; ++a) vpos_[j][a] = g.vertex(j).pos()[a];
  }
  auto vp = [&](std::uint32_t j, int a) { return g.vertex(j).pos()[a]; };

  // Reverse adjacency, and the largest displacement per unit cost (bounds the search domain).
  std::vector<std::vector<ReverseEdge>> rev(n_);
  double reach_per_cost = 0;
  int step = 1;  // the most tiles an edge moves along an axis
  for (std::uint32_t i = 0; i < n_; ++i) {
    for (const LatticeEdge& e : g.out_edges(i)) {
      ReverseEdge r;
      r.from = i;
      r.cost = e.cost;
      double disp2 = 0;
      for (int a = 0; a < d; ++a) {
        r.tile[a] = e.tile[a];
        step = std::max(step, std::abs(static_cast<int>(e.tile[a])));
        const double D = e.tile[a] * P + vp(e.to, a) - vp(i, a);
        disp2 += D * D;
      }
      if (!(e.cost > 0)) throw InvalidArgument("cost-to-go table: an edge has a cost <= 0");
      reach_per_cost = std::max(reach_per_cost, std::sqrt(disp2) / e.cost);
      rev[e.to].push_back(r);
    }
  }
  const double vmax = g.dynamics().limits.vmax;
  const double rho = g.params().rho;
  limit_ = opt_.cost_limit;
  if (limit_ == 0) {
    const double span = (opt_.radius_tiles + 1) * P;
    limit_ = 1.25 * (std::isfinite(vmax) && rho > 0 ? rho * span / vmax : span / std::max(reach_per_cost, 1e-12));
  }
  const int cpt = opt_.cells_per_tile;
  const double cw = P / cpt;
  auto cell_coords = [&](std::size_t c) {
    std::array<int, 3> o{0, 0, 0};
    for (int a = 0; a < d; ++a) {
      o[a] = static_cast<int>(c % cpt);
      c /= cpt;
    }
    return o;
  };
  // Domain of the backward Dijkstras for a limit: no state further out can be settled within
  // it. Throws when the table or the per-Dijkstra arrays would exceed 512 MB.
  const int sr = static_cast<int>(std::ceil(opt_.tolerance / P)) + 2;  // seed tiles
  auto domain = [&](double limit, bool throw_if_big) {
    const int M = std::max({opt_.radius_tiles, sr, static_cast<int>(std::ceil((reach_per_cost * limit + opt_.tolerance) / P + 1.5))});
    const std::size_t dtiles = static_cast<std::size_t>(std::pow(2 * M + 1, d));
    const double table_bytes = static_cast<double>(cells_) * (static_cast<double>(tiles_) + opt_.directions + 26) * n_ * 4;
    const double work_bytes = static_cast<double>(dtiles) * n_ * 8 * 2;
    if (table_bytes > 512e6 || work_bytes > 512e6 || dtiles * n_ >= 0xffffffffULL) {
      if (!throw_if_big) return -1;
      throw InvalidArgument(fmt::format("cost-to-go table: {:.0f} MB of table and {:.0f} MB per Dijkstra exceed 512 MB "
                                        "(fewer cells_per_tile, a smaller radius_tiles or cost_limit)",
                                        table_bytes / 1e6, work_bytes / 1e6));
    }
    return M;
  };
  const int R = opt_.radius_tiles;
  // The automatic limit starts from the cost of crossing the table at vmax and doubles (up to
  // 4 times, within the memory bound) while more than 5 % of the table's states are unsettled,
  // i.e. only bounded by the limit: a capped table is a weak one.
  for (int attempt = 0;; ++attempt) {
  const int M = domain(limit_, true);
  const int dside = 2 * M + 1;
  const std::size_t dtiles = static_cast<std::size_t>(std::pow(dside, d));
  near_.assign(cells_ * tiles_ * n_, 0.0f);
  std::vector<std::uint64_t> settled(cells_, 0);

  tbb::parallel_for(std::size_t{0}, cells_, [&](std::size_t c) {
    const std::array<int, 3> o = cell_coords(c);
    std::vector<double> dist(dtiles * n_, kInf);
    MinHeap heap;
    auto dlin = [&](const std::array<int, 3>& t) {
      std::size_t k = 0;
      for (int a = d - 1; a >= 0; --a) k = k * dside + static_cast<std::size_t>(t[a] + M);
      return k;
    };
    // Seeds: every state within `tolerance` of the goal cell's box.
    std::array<int, 3> t{0, 0, 0};
    std::function<void(int)> seed = [&](int a) {
      if (a == d) {
        for (std::uint32_t j = 0; j < n_; ++j) {
          double g2 = 0;
          for (int b = 0; b < d; ++b) {
            const double p = t[b] * P + vp(j, b), lo = o[b] * cw, hi = lo + cw;
            const double gap = p < lo ? lo - p : (p > hi ? p - hi : 0.0);
            g2 += gap * gap;
          }
          if (g2 <= opt_.tolerance * opt_.tolerance) {
            const std::size_t s = dlin(t) * n_ + j;
            dist[s] = 0;
            heap.push({0.0, static_cast<std::uint32_t>(s)});
          }
        }
        return;
      }
      for (t[a] = -sr; t[a] <= sr; ++t[a]) seed(a + 1);
      t[a] = 0;
    };
    seed(0);
    std::uint64_t count = 0;
    while (!heap.empty()) {
      const auto [dc, s] = heap.top();
      heap.pop();
      if (dc > dist[s]) continue;
      if (dc > limit_) break;
      ++count;
      const std::uint32_t j = static_cast<std::uint32_t>(s % n_);
      std::size_t k = s / n_;
      std::array<int, 3> ts{0, 0, 0};
      for (int a = 0; a < d; ++a) {
        ts[a] = static_cast<int>(k % dside) - M;
        k /= dside;
      }
      for (const ReverseEdge& r : rev[j]) {
        std::array<int, 3> tf{0, 0, 0};
        bool inside = true;
        for (int a = 0; a < d; ++a) {
          tf[a] = ts[a] - r.tile[a];
          inside = inside && tf[a] >= -M && tf[a] <= M;
        }
        if (!inside) continue;
        const std::size_t f = dlin(tf) * n_ + r.from;
        const double nd = dc + r.cost;
        if (nd < dist[f]) {
          dist[f] = nd;
          heap.push({nd, static_cast<std::uint32_t>(f)});
        }
      }
    }
    settled[c] = count;
    // Keep the table's tiles; anything not settled within the limit costs at least the limit.
    for (std::size_t tt = 0; tt < tiles_; ++tt) {
      std::array<int, 3> tb{0, 0, 0};
      std::size_t k = tt;
      for (int a = 0; a < d; ++a) {
        tb[a] = static_cast<int>(k % side_) - R;
        k /= side_;
      }
      const std::size_t base = dlin(tb) * n_;
      float* out = &near_[(c * tiles_ + tt) * n_];
      for (std::uint32_t j = 0; j < n_; ++j) out[j] = round_down(std::min(dist[base + j], limit_));
    }
  });
  for (auto s : settled) settled_ += s;
  std::size_t capped = 0;
  const float cap = round_down(limit_);
  for (float v : near_) capped += v >= cap;
  unsettled_ = static_cast<double>(capped) / static_cast<double>(std::max<std::size_t>(near_.size(), 1));
  if (opt_.cost_limit > 0 || unsettled_ <= 0.05 || attempt >= 4 || domain(2 * limit_, false) < 0) break;
  limit_ *= 2;
  settled_ = 0;
  }

  // Far field: directions, kappa per direction, psi per (cell, direction).
  if (d == 2) {
    for (int k = 0; k < opt_.directions; ++k) {
      const double th = 2 * M_PI * k / opt_.directions;
      dirs_.push_back({std::cos(th), std::sin(th), 0});
    }
  } else {
    for (int z = -1; z <= 1; ++z)
      for (int y = -1; y <= 1; ++y)
        for (int x = -1; x <= 1; ++x) {
          if (x == 0 && y == 0 && z == 0) continue;
          const double nrm = std::sqrt(static_cast<double>(x * x + y * y + z * z));
          dirs_.push_back({x / nrm, y / nrm, z / nrm});
        }
  }
  const std::size_t W = dirs_.size();
  // Edges as flat arrays (from, to, cost, displacement) for the rate and potential passes.
  struct FlatEdge {
    std::uint32_t from, to;
    double cost;
    std::array<double, 3> disp;
  };
  std::vector<FlatEdge> flat;
  for (std::uint32_t i = 0; i < n_; ++i)
    for (const LatticeEdge& e : g.out_edges(i)) {
      FlatEdge f{i, e.to, e.cost, {0, 0, 0}};
      for (int a = 0; a < d; ++a) f.disp[a] = e.tile[a] * P + vp(e.to, a) - vp(i, a);
      flat.push_back(f);
    }
  // kappa_w: the largest rate for which no cycle of the tiled graph has a negative reduced cost
  // sum_e (c_e - kappa <w, Delta_e>), i.e. the lattice's best cost per metre along w (a
  // minimum-ratio cycle), found by bisection between the edge-wise ratio (always feasible) and
  // above; each test is a Bellman-Ford pass sequence whose potential pi (pi(to) <= pi(from) +
  // r_e) certifies feasibility, and a cycle in its parent graph certifies a negative cycle.
  kappa_.assign(W, 0.0);
  std::vector<std::vector<double>> pi(W);
  tbb::parallel_for(std::size_t{0}, W, [&](std::size_t w) {
    std::vector<double> proj(flat.size());
    double lo = kInf;
    for (std::size_t k = 0; k < flat.size(); ++k) {
      proj[k] = 0;
      for (int a = 0; a < d; ++a) proj[k] += dirs_[w][a] * flat[k].disp[a];
      if (proj[k] > 1e-12) lo = std::min(lo, flat[k].cost / proj[k]);
    }
    std::vector<double> pot(n_, 0.0);
    if (!std::isfinite(lo)) {  // no edge moves along w: nothing bounds the rate
      pi[w] = pot;
      return;
    }
    lo *= 1 - 1e-12;
    std::vector<std::uint32_t> parent(n_);
    std::vector<std::uint8_t> mark(n_);
    // True (and pot = a certificate) when no negative cycle exists at rate kap.
    auto feasible = [&](double kap, std::vector<double>& out) {
      out.assign(n_, 0.0);
      parent.assign(n_, kNone32);
      for (std::size_t pass = 0; pass <= n_; ++pass) {
        bool changed = false;
        for (std::size_t k = 0; k < flat.size(); ++k) {
          const double nv = out[flat[k].from] + flat[k].cost - kap * proj[k];
          if (nv < out[flat[k].to] - 1e-12 * (1 + std::abs(nv))) {
            out[flat[k].to] = nv;
            parent[flat[k].to] = flat[k].from;
            changed = true;
          }
        }
        if (!changed) return true;
        // A cycle in the parent graph is a negative cycle.
        std::fill(mark.begin(), mark.end(), 0);
        for (std::uint32_t v = 0; v < n_; ++v) {
          if (mark[v]) continue;
          std::uint32_t u = v;
          while (u != kNone32 && mark[u] == 0) {
            mark[u] = 1;
            u = parent[u];
          }
          if (u != kNone32 && mark[u] == 1) return false;
          for (u = v; u != kNone32 && mark[u] == 1; u = parent[u]) mark[u] = 2;
        }
      }
      return false;
    };
    double hi = lo * 1.25;
    std::vector<double> trial;
    if (!feasible(lo, pot)) {
      // Cannot happen (every reduced cost is >= 0 at the edge-wise ratio); keep rate 0.
      kappa_[w] = 0;
      pi[w].assign(n_, 0.0);
      return;
    }
    while (feasible(hi, trial)) {
      lo = hi;
      pot = trial;
      hi *= 1.25;
    }
    for (int it = 0; it < 14; ++it) {
      const double mid = 0.5 * (lo + hi);
      if (feasible(mid, trial)) {
        lo = mid;
        pot = trial;
      } else {
        hi = mid;
      }
    }
    kappa_[w] = lo;
    pi[w] = pot;

  });
  psi_.assign(cells_ * W * n_, 0.0f);
  tbb::parallel_for(std::size_t{0}, cells_ * W, [&](std::size_t cw_idx) {
    const std::size_t c = cw_idx / W, w = cw_idx % W;
    const std::array<int, 3> o = cell_coords(c);
    const double kap = kappa_[w];
    const std::vector<double>& pot = pi[w];
    std::vector<double> psi(n_, kInf);
    // b(i): the least H(u) - kappa <w, ref - pos(u)> over the copies u of vertex i where a
    // path from outside can enter the table: an edge moves at most `step` tiles per axis, so
    // its first table state lies in the ring |tile|_inf > R - step.
    for (std::size_t tt = 0; tt < tiles_; ++tt) {
      std::array<int, 3> tb{0, 0, 0};
      std::size_t k = tt;
      int ring = 0;
      for (int a = 0; a < d; ++a) {
        tb[a] = static_cast<int>(k % side_) - R;
        ring = std::max(ring, std::abs(tb[a]));
        k /= side_;
      }
      if (ring <= R - step) continue;
      const float* h = &near_[(c * tiles_ + tt) * n_];
      for (std::uint32_t i = 0; i < n_; ++i) {
        double proj = 0;
        for (int a = 0; a < d; ++a) proj += dirs_[w][a] * (o[a] * cw - (tb[a] * P + vp(i, a)));
        psi[i] = std::min(psi[i], static_cast<double>(h[i]) - kap * proj);
      }
    }
    // psi(i) = min(b(i), min_e r_e + psi(to_e)). The reduced costs r_e may be negative, but
    // r'_e = r_e + pi(from) - pi(to) >= 0 (Johnson): one multi-source Dijkstra backwards on
    // psi' = psi + pi, then psi = psi' - pi.
    for (std::uint32_t i = 0; i < n_; ++i) psi[i] += pot[i];
    MinHeap heap;
    for (std::uint32_t i = 0; i < n_; ++i) heap.push({psi[i], i});
    while (!heap.empty()) {
      const auto [pv, j] = heap.top();
      heap.pop();
      if (pv > psi[j]) continue;
      for (const ReverseEdge& r : rev[j]) {
        double proj = 0;
        for (int a = 0; a < d; ++a) proj += dirs_[w][a] * (r.tile[a] * P + vp(j, a) - vp(r.from, a));
        const double re = std::max(0.0, r.cost - kap * proj + pot[r.from] - pot[j]);
        if (pv + re < psi[r.from]) {
          psi[r.from] = pv + re;
          heap.push({pv + re, r.from});
        }
      }
    }
    float* out = &psi_[(c * W + w) * n_];
    for (std::uint32_t i = 0; i < n_; ++i) out[i] = round_down(psi[i] - pot[i]);
  });
  build_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

CostToGoTable::Query CostToGoTable::prepare(const VecX& goal_rel, double tolerance) const {
  Query q;
  if (goal_rel.size() != dim_ || !goal_rel.allFinite() || !(tolerance <= opt_.tolerance)) return q;
  const int cpt = opt_.cells_per_tile;
  std::size_t cell = 0, mul = 1;
  for (int a = 0; a < dim_; ++a) {
    const double u = goal_rel[a] / period_;
    const double ft = std::floor(u);
    int o = static_cast<int>(std::floor((u - ft) * cpt));
    o = std::clamp(o, 0, cpt - 1);
    q.goal_tile[a] = static_cast<int>(ft);
    q.reference[a] = ft * period_ + o * period_ / cpt;
    cell += static_cast<std::size_t>(o) * mul;
    mul *= static_cast<std::size_t>(cpt);
  }
  // Rounding at a cell boundary: the goal must lie in the cell's box [reference, + width].
  for (int a = 0; a < dim_; ++a) {
    const double lo = q.reference[a], hi = lo + period_ / cpt;
    if (goal_rel[a] < lo - 1e-9 || goal_rel[a] > hi + 1e-9) return Query{};
  }
  q.cell = cell;
  q.usable = true;
  return q;
}

bool CostToGoTable::in_table(const Query& q, const std::array<int, 3>& tile) const {
  for (int a = 0; a < dim_; ++a)
    if (std::abs(tile[a] - q.goal_tile[a]) > opt_.radius_tiles) return false;
  return true;
}

double CostToGoTable::bound(const Query& q, std::uint32_t v, const std::array<int, 3>& tile) const {
  if (!q.usable || v >= n_) return 0;
  const int R = opt_.radius_tiles;
  if (in_table(q, tile)) {
    std::size_t tt = 0;
    for (int a = dim_ - 1; a >= 0; --a) tt = tt * side_ + static_cast<std::size_t>(tile[a] - q.goal_tile[a] + R);
    return std::max(0.0, static_cast<double>(near_[(q.cell * tiles_ + tt) * n_ + v]));
  }
  double delta[3] = {0, 0, 0};
  for (int a = 0; a < dim_; ++a) delta[a] = q.reference[a] - (tile[a] * period_ + vpos_[v][a]);
  const std::size_t W = dirs_.size();
  const float* psi = &psi_[q.cell * W * n_];
  double best = 0;
  for (std::size_t w = 0; w < W; ++w) {
    double proj = 0;
    for (int a = 0; a < dim_; ++a) proj += dirs_[w][a] * delta[a];
    best = std::max(best, kappa_[w] * proj + static_cast<double>(psi[w * n_ + v]));
  }
  return best;
}

}  // namespace canopy
