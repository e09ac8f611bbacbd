#include "canopy/lattice/config.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

namespace canopy {
namespace {

const char* kGood = R"(
dim: 2
order: 3
vmax: 5
amax: 3
rho: 10
pmax: 4
tiled: true
dispersion: both_ways
samples: 1000
seed: 4
max_vertices: 100
family: [10, 50, 100]
)";

std::string with(const std::string& key, const std::string& line) {
  // Replaces the line of `key` (or appends `line` when the key is absent / empty line: removes it).
  std::string out;
  std::size_t pos = 0;
  const std::string text = kGood;
  bool replaced = false;
  while (pos < text.size()) {
    const auto nl = text.find('\n', pos);
    const std::string l = text.substr(pos, nl - pos);
    if (l.rfind(key + ":", 0) == 0) {
      if (!line.empty()) out += line + "\n";
      replaced = true;
    } else {
      out += l + "\n";
    }
    pos = nl + 1;
  }
  if (!replaced) out += line + "\n";
  return out;
}

TEST(BuildConfig, ParsesEveryField) {
  const auto cfg = parse_build_config(kGood, "good.yaml");
  EXPECT_EQ(cfg.params.dynamics.dim, 2);
  EXPECT_EQ(cfg.params.dynamics.order, 3);
  EXPECT_EQ(cfg.params.dynamics.limits.vmax, 5);
  EXPECT_EQ(cfg.params.dynamics.limits.amax, 3);
  EXPECT_EQ(cfg.params.dynamics.limits.jmax, kInf);
  EXPECT_EQ(cfg.params.rho, 10);
  EXPECT_EQ(cfg.params.max_duration, 20);
  EXPECT_EQ(cfg.params.pmax, 4);
  EXPECT_TRUE(cfg.params.tiled);
  EXPECT_EQ(cfg.params.dispersion, DispersionKind::both_ways);
  EXPECT_EQ(cfg.params.samples, 1000u);
  EXPECT_EQ(cfg.params.seed, 4u);
  EXPECT_EQ(cfg.params.edge_factor, 2);
  EXPECT_EQ(cfg.max_vertices, 100u);
  EXPECT_EQ(cfg.family, (std::vector<std::uint32_t>{10, 50, 100}));
  EXPECT_TRUE(cfg.store_polynomials);
  EXPECT_EQ(cfg.source, "good.yaml");
  const auto j = parse_build_config(with("order", "order: 3\njmax: 20\nedge_factor: 2.5\nstore_polynomials: false"), "x");
  EXPECT_EQ(j.params.dynamics.limits.jmax, 20);
  EXPECT_EQ(j.params.edge_factor, 2.5);
  EXPECT_FALSE(j.store_polynomials);
}

void expect_rejected(const std::string& yaml, const std::string& field, const std::string& problem_part) {
  try {
    parse_build_config(yaml, "bad.yaml");
    ADD_FAILURE() << "accepted a config with a bad " << field << ":\n" << yaml;
  } catch (const FormatError& e) {
    EXPECT_EQ(e.file(), "bad.yaml");
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_THAT(e.problem(), ::testing::HasSubstr(problem_part)) << e.what();
  }
}

TEST(BuildConfig, RejectsBadFieldsNamingThem) {
  expect_rejected(with("dim", "dim: 4"), "dim", "2 or 3");
  expect_rejected(with("dim", "dim: two"), "dim", "not an integer");
  expect_rejected(with("dim", ""), "dim", "missing");
  expect_rejected(with("order", "order: 1"), "order", "2 or 3");
  expect_rejected(with("vmax", "vmax: -1"), "vmax", "positive");
  expect_rejected(with("vmax", "vmax: .inf"), "vmax", "finite");
  expect_rejected(with("amax", "amax: fast"), "amax", "not a number");
  expect_rejected(with("amax", "amax: .nan"), "amax", "NaN");
  expect_rejected(with("rho", "rho: 0"), "rho", "positive");
  expect_rejected(with("pmax", "pmax: [1, 2]"), "pmax", "single value");
  expect_rejected(with("tiled", "tiled: maybe"), "tiled", "true or false");
  expect_rejected(with("dispersion", "dispersion: sideways"), "dispersion", "sideways");
  expect_rejected(with("samples", "samples: 0"), "samples", "at least 1");
  expect_rejected(with("samples", "samples: 10.5"), "samples", "not an integer");
  expect_rejected(with("seed", "seed: -3"), "seed", "non-negative");
  expect_rejected(with("max_vertices", "max_vertices: 2000"), "max_vertices", "exceeds samples");
  expect_rejected(with("family", "family: [10, 10, 100]"), "family[1]", "ascending");
  expect_rejected(with("family", "family: [10, 500]"), "family[1]", "outside");
  expect_rejected(with("family", "family: []"), "family", "at least one");
  expect_rejected(with("family", "family: 10"), "family", "list");
  expect_rejected(with("family", "family: [10, x]"), "family[1]", "not an integer");
  expect_rejected(with("edge_factor", "edge_factor: 0.5"), "edge_factor", ">= 1");
  expect_rejected(with("order", "order: 2\njmax: 5"), "jmax", "order is 2");
  expect_rejected(with("colour", "colour: blue"), "colour", "unknown key");
}

TEST(BuildConfig, RejectsMalformedYamlAndMissingFile) {
  EXPECT_THROW(parse_build_config("dim: [2\n", "broken.yaml"), FormatError);
  EXPECT_THROW(parse_build_config("- 1\n- 2\n", "list.yaml"), FormatError);
  EXPECT_THROW(read_build_config("/nonexistent/lattice.yaml"), FormatError);
}

TEST(BuildConfig, ShippedConfigsAreValid) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(CANOPY_SOURCE_DIR) / "data" / "lattices";
  int n = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    const auto cfg = read_build_config(entry.path().string());
    EXPECT_GE(cfg.family.size(), 1u);
    EXPECT_EQ(cfg.family.back(), cfg.max_vertices);
    ++n;
  }
  EXPECT_GE(n, 1);
}

}  // namespace
}  // namespace canopy
