#include "canopy/experiments/tables.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <limits>
#include <numeric>

#include "canopy/core/error.hpp"

namespace canopy {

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

nlohmann::json summary_to_json(const Summary& s) {
  return {{"n", s.n},
          {"mean", json_number(s.mean)},
          {"std", json_number(s.stddev)},
          {"median", json_number(s.median)},
          {"q25", json_number(s.q25)},
          {"q75", json_number(s.q75)},
          {"min", json_number(s.min)},
          {"max", json_number(s.max)}};
}

void Table::add(std::vector<std::string> row) {
  if (row.size() != columns_.size())
    throw InvalidArgument(fmt::format("table: row of {} cells for {} columns", row.size(), columns_.size()));
  rows_.push_back(std::move(row));
}

const std::string& Table::cell(std::size_t row, const std::string& column) const {
  const auto it = std::find(columns_.begin(), columns_.end(), column);
  if (it == columns_.end()) throw InvalidArgument(fmt::format("table: no column '{}'", column));
  return rows_.at(row)[static_cast<std::size_t>(it - columns_.begin())];
}

std::string Table::csv() const {
  std::string out;
  auto line = [&](const std::vector<std::string>& r) {
    for (std::size_t i = 0; i < r.size(); ++i) {
      if (i) out += ',';
      if (r[i].find_first_of(",\"\n") == std::string::npos) {
        out += r[i];
        continue;
      }
      out += '"';
      for (char c : r[i]) out += c == '"' ? std::string("\"\"") : std::string(1, c);
      out += '"';
    }
    out += '\n';
  };
  line(columns_);
  for (const auto& r : rows_) line(r);
  return out;
}

std::string Table::markdown() const {
  std::vector<std::size_t> w(columns_.size(), 3);
  for (std::size_t i = 0; i < columns_.size(); ++i) w[i] = std::max(w[i], columns_[i].size());
  for (const auto& r : rows_)
    for (std::size_t i = 0; i < r.size(); ++i) w[i] = std::max(w[i], r[i].size());
  auto line = [&](const std::vector<std::string>& r) {
    std::string s = "|";
    for (std::size_t i = 0; i < w.size(); ++i) s += " " + r[i] + std::string(w[i] - r[i].size(), ' ') + " |";
    return s + "\n";
  };
  std::string s = line(columns_) + "|";
  for (auto x : w) s += std::string(x + 2, '-') + "|";
  s += "\n";
  for (const auto& r : rows_) s += line(r);
  return s;
}

std::string format_number(double v) {
  if (std::isnan(v)) return "";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{:.6g}", v);
}

std::string format_bool(bool b) { return b ? "true" : "false"; }

std::string format_mean_std(const Summary& s, int precision) {
  if (s.n == 0) return "-";
  return fmt::format("{:.{}f} ± {:.{}f}", s.mean, precision, s.stddev, precision);
}

nlohmann::json json_number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

void write_text_file(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw Error(fmt::format("{}: cannot open for writing", path.string()));
  out << text;
  if (!out) throw Error(fmt::format("{}: write failed", path.string()));
}

}  // namespace canopy
