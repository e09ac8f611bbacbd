#include "bench_common.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fmt/format.h>
#include <fstream>
#include <iostream>
#include <limits>
#include <numeric>

#include "canopy/core/error.hpp"
#include "canopy/lattice/builder.hpp"
#include "canopy/lattice/config.hpp"
#include "canopy/lattice/io.hpp"
#include "plot.hpp"

namespace canopy::cli::bench {

Lattice load_lattice_or_build(const std::string& path, bool quiet) {
  namespace fs = std::filesystem;
  if (!fs::exists(path)) throw FormatError(path, "", "no such file");
  const std::string ext = fs::path(path).extension().string();
  if (ext == ".yaml" || ext == ".yml") {
    BuildConfig cfg = read_build_config(path);
    cfg.params.software_version = CANOPY_VERSION;
    if (!quiet) std::fprintf(stderr, "bench: building the lattice of %s ...\n", path.c_str());
    const auto t0 = std::chrono::steady_clock::now();
    Lattice lat = build_lattice(cfg);
    if (!quiet)
      std::fprintf(stderr, "bench: built %zu vertices, %zu edges in %.1f s\n", lat.vertices.size(), lat.edges.size(),
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    return lat;
  }
  Lattice lat = read_lattice(path);
  if (!lat.unsearchable_reason.empty()) throw FormatError(path, "", "cannot be searched: " + lat.unsearchable_reason);
  return lat;
}

std::unique_ptr<tbb::global_control> limit_threads(int threads) {
  if (threads <= 0) return nullptr;
  return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                               static_cast<std::size_t>(threads));
}

double quantile_sorted(const std::vector<double>& v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  const double w = pos - static_cast<double>(lo);
  return v[lo] * (1 - w) + v[hi] * w;
}

Summary summarize(std::vector<double> values) {
  Summary s;
  s.n = values.size();
  if (values.empty()) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    s.mean = s.stddev = s.median = s.q25 = s.q75 = s.min = s.max = nan;
    return s;
  }
  std::sort(values.begin(), values.end());
  s.mean = std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(s.n);
  double ss = 0;
  for (double v : values) ss += (v - s.mean) * (v - s.mean);
  s.stddev = s.n > 1 ? std::sqrt(ss / static_cast<double>(s.n - 1)) : 0.0;
  s.median = quantile_sorted(values, 0.5);
  s.q25 = quantile_sorted(values, 0.25);
  s.q75 = quantile_sorted(values, 0.75);
  s.min = values.front();
  s.max = values.back();
  return s;
}

void Csv::add(std::vector<std::string> row) {
  if (row.size() != columns_.size())
    throw InvalidArgument(fmt::format("csv: row of {} values for {} columns", row.size(), columns_.size()));
  rows_.push_back(std::move(row));
}

void Csv::write(const std::filesystem::path& path) const {
  std::ofstream out(path);
  if (!out) throw Error(fmt::format("{}: cannot open for writing", path.string()));
  auto line = [&](const std::vector<std::string>& r) {
    for (std::size_t i = 0; i < r.size(); ++i) {
      if (i) out << ',';
      const bool quote = r[i].find_first_of(",\"\n") != std::string::npos;
      if (!quote) {
        out << r[i];
        continue;
      }
      out << '"';
      for (char c : r[i]) out << (c == '"' ? std::string("\"\"") : std::string(1, c));
      out << '"';
    }
    out << '\n';
  };
  line(columns_);
  for (const auto& r : rows_) line(r);
  if (!out) throw Error(fmt::format("{}: write failed", path.string()));
}

std::string num(double v) {
  if (std::isnan(v)) return "";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{:.6g}", v);
}

std::string boolean(bool b) { return b ? "true" : "false"; }

std::string Table::markdown() const {
  std::vector<std::size_t> w(header_.size(), 3);
  for (std::size_t i = 0; i < header_.size(); ++i) w[i] = std::max(w[i], header_[i].size());
  for (const auto& r : rows_)
    for (std::size_t i = 0; i < r.size() && i < w.size(); ++i) w[i] = std::max(w[i], r[i].size());
  auto line = [&](const std::vector<std::string>& r) {
    std::string s = "|";
    for (std::size_t i = 0; i < w.size(); ++i) {
      const std::string& c = i < r.size() ? r[i] : std::string();
      s += " " + c + std::string(w[i] - c.size(), ' ') + " |";
    }
    return s + "\n";
  };
  std::string s = line(header_);
  s += "|";
  for (auto x : w) s += std::string(x + 2, '-') + "|";
  s += "\n";
  for (const auto& r : rows_) s += line(r);
  return s;
}

std::string mean_pm(const Summary& s, int precision) {
  if (s.n == 0) return "-";
  return fmt::format("{:.{}f} ± {:.{}f}", s.mean, precision, s.stddev, precision);
}

nlohmann::json jnum(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

void write_and_print(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path);
  if (!out) throw Error(fmt::format("{}: cannot open for writing", path.string()));
  out << text;
  std::fwrite(text.data(), 1, text.size(), stdout);
  std::fflush(stdout);
}

void figure(const SuiteOptions& o, const std::string& script, const nlohmann::json& data, const std::string& name) {
  {
    std::ofstream out(o.out_dir / (name + ".json"));
    out << data.dump() << "\n";
  }
  if (!o.figures) return;
  try {
    make_figure(script, data, o.out_dir / (name + ".png"));
  } catch (const Error& e) {
    std::fprintf(stderr, "bench: figure %s.png not made: %s\n", name.c_str(), e.what());
  }
}

void progress(const SuiteOptions& o, const std::string& suite, std::size_t done, std::size_t total) {
  if (o.quiet) return;
  std::fprintf(stderr, "%s: %zu/%zu runs\n", suite.c_str(), done, total);
}

}  // namespace canopy::cli::bench
