#pragma once
/// @file Shared pieces of the experiment suites of `canopy bench` (cmd_bench.cpp): the
/// options every suite takes, lattice loading (a build config is built in memory, a lattice
/// file is read), summary statistics, runs.csv writing and the printed tables.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <tbb/global_control.h>
#include <vector>

#include "canopy/lattice/lattice.hpp"

namespace canopy::cli::bench {

/// A 2D point or vector (the suites' worlds, starts and goals).
inline VecX v2(double x, double y) {
  VecX v(2);
  v << x, y;
  return v;
}

/// Options shared by every suite.
struct SuiteOptions {
  std::filesystem::path out_dir;  ///< -o DIR (created)
  int runs = 0;                   ///< --seeds / --maps: number of seeded runs (0: the suite's full size)
  std::uint64_t seed = 1;         ///< first seed; run i uses seed + i
  int threads = 0;                ///< 0: every core TBB sees
  bool figures = true;            ///< --no-figures skips the PNGs
  std::string lattice;            ///< build config (.yaml) or lattice file; "" = the suite's default
  bool quiet = false;             ///< no progress lines on stderr
};

/// The lattice of `path`: a build config (.yaml / .yml) is built (progress on stderr unless
/// quiet), anything else is read as a lattice file. Throws FormatError for unusable input.
Lattice load_lattice_or_build(const std::string& path, bool quiet);

/// Limits TBB to `threads` (nothing when <= 0).
std::unique_ptr<tbb::global_control> limit_threads(int threads);

/// Summary of a sample (NaN fields when empty).
struct Summary {
  std::size_t n = 0;
  double mean = 0, stddev = 0, median = 0, q25 = 0, q75 = 0, min = 0, max = 0;
};
Summary summarize(std::vector<double> values);
/// Linear-interpolated quantile of sorted values (q in [0, 1]); NaN when empty.
double quantile_sorted(const std::vector<double>& sorted, double q);

/// A CSV table written as it is filled; values are formatted by the caller or by num().
class Csv {
 public:
  explicit Csv(std::vector<std::string> columns) : columns_(std::move(columns)) {}
  /// Adds a row; throws InvalidArgument when its length differs from the header's.
  void add(std::vector<std::string> row);
  void write(const std::filesystem::path& path) const;
  const std::vector<std::string>& columns() const { return columns_; }
  std::size_t size() const { return rows_.size(); }

 private:
  std::vector<std::string> columns_;
  std::vector<std::vector<std::string>> rows_;
};

/// "%.6g", "" for NaN (a missing value: e.g. the cost of a failed run), "inf" / "-inf".
std::string num(double v);
std::string boolean(bool b);

/// A fixed-width text table for the terminal (and for pasting into docs/results.md as a
/// Markdown table: the rows are printed in Markdown pipe syntax).
class Table {
 public:
  explicit Table(std::vector<std::string> header) : header_(std::move(header)) {}
  void add(std::vector<std::string> row) { rows_.push_back(std::move(row)); }
  std::string markdown() const;

 private:
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

/// "12.3 +- 4.5" from a summary (mean and standard deviation), "-" when empty.
std::string mean_pm(const Summary& s, int precision = 2);

/// JSON number, or null when not finite.
nlohmann::json jnum(double v);

/// Writes `text` to DIR/name and prints it to stdout.
void write_and_print(const std::filesystem::path& path, const std::string& text);

/// Makes DIR/name.png from `data` with the embedded script `script` (also saves the data as
/// DIR/name.json); a failing figure is reported on stderr and does not fail the suite.
void figure(const SuiteOptions& o, const std::string& script, const nlohmann::json& data, const std::string& name);

/// Progress line on stderr ("suite: done/total") unless quiet.
void progress(const SuiteOptions& o, const std::string& suite, std::size_t done, std::size_t total);

}  // namespace canopy::cli::bench
