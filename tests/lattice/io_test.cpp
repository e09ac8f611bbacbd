// canopy's lattice file: round trips, determinism, rejection of corrupt / incompatible files.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "canopy/lattice/io.hpp"

namespace canopy {
namespace {

using ::testing::HasSubstr;
using nlohmann::json;

/// A hand-made lattice with random but valid content.
Lattice make_lattice(int d, int q, bool polys, bool infinite_prefix, std::uint64_t seed = 1) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Lattice L;
  auto& p = L.params;
  p.dynamics.dim = d;
  p.dynamics.order = q;
  p.dynamics.limits.vmax = 5.0;
  p.dynamics.limits.amax = 3.0;
  p.dynamics.limits.jmax = q == 3 ? kInf : 7.5;  // an infinite limit must survive too
  p.rho = 10.0 + 0.1 * static_cast<double>(seed);
  p.max_duration = 12.5;
  p.pmax = 4.0;
  p.tiled = (seed % 2) == 1;
  p.dispersion = static_cast<DispersionKind>(seed % 3);
  p.samples = 123456789012ull;
  p.seed = 0xfedcba9876543210ull;
  p.edge_factor = 2.25;
  p.software_version = "0.1.0-test";
  const int n = 12;
  for (int i = 0; i < n; ++i) {
    State s(d, q);
    if (i > 0)
      for (int a = 0; a < d; ++a) {
        s(0, a) = 4.0 * u(rng);
        s(1, a) = 5.0 * u(rng);
        if (q == 3) s(2, a) = 3.0 * u(rng);
      }
    L.vertices.push_back(s);
    L.dispersion_list.push_back(infinite_prefix && i < 3 ? kInf : 100.0 / (i + 1) + 0.123456789);
  }
  L.family = {4, 8, 12};
  for (std::uint32_t i = 0; i < static_cast<std::uint32_t>(n); ++i)
    for (std::uint32_t j = 0; j < static_cast<std::uint32_t>(n); j += 3) {
      StoredEdge e;
      e.from = i;
      e.to = j;
      if (p.tiled) e.tile = {static_cast<std::int8_t>((i + j) % 3 - 1), static_cast<std::int8_t>(j % 3 - 1),
                             static_cast<std::int8_t>(d == 3 ? static_cast<int>(i % 3) - 1 : 0)};
      e.duration = 0.5 + (u(rng) + 1.0);
      e.cost = p.rho * e.duration + 3.0 * (u(rng) + 1.0);
      L.edges.push_back(e);
      if (polys) {
        PolySegment s(d, q == 3 ? 6 : 4, e.duration);
        for (int a = 0; a < d; ++a)
          for (int k = 0; k < s.num_coeffs(); ++k) s.coeff(a, k) = u(rng) * std::pow(10.0, -k);
        L.segments.push_back(s);
      }
    }
  L.origin = seed % 2 ? "" : "hand-made";
  L.unsearchable_reason = seed % 4 == 2 ? "cost only" : "";
  return L;
}

bool same_double(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expect_equal(const Lattice& a, const Lattice& b) {
  const auto &p = a.params, &r = b.params;
  EXPECT_EQ(p.dynamics.dim, r.dynamics.dim);
  EXPECT_EQ(p.dynamics.order, r.dynamics.order);
  EXPECT_TRUE(same_double(p.dynamics.limits.vmax, r.dynamics.limits.vmax));
  EXPECT_TRUE(same_double(p.dynamics.limits.amax, r.dynamics.limits.amax));
  EXPECT_TRUE(same_double(p.dynamics.limits.jmax, r.dynamics.limits.jmax));
  EXPECT_TRUE(same_double(p.rho, r.rho));
  EXPECT_TRUE(same_double(p.max_duration, r.max_duration));
  EXPECT_TRUE(same_double(p.pmax, r.pmax));
  EXPECT_EQ(p.tiled, r.tiled);
  EXPECT_EQ(p.dispersion, r.dispersion);
  EXPECT_EQ(p.samples, r.samples);
  EXPECT_EQ(p.seed, r.seed);
  EXPECT_TRUE(same_double(p.edge_factor, r.edge_factor));
  EXPECT_EQ(p.software_version, r.software_version);
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  for (std::size_t i = 0; i < a.vertices.size(); ++i) EXPECT_TRUE(a.vertices[i] == b.vertices[i]) << i;
  ASSERT_EQ(a.dispersion_list.size(), b.dispersion_list.size());
  for (std::size_t i = 0; i < a.dispersion_list.size(); ++i)
    EXPECT_TRUE(same_double(a.dispersion_list[i], b.dispersion_list[i])) << i;
  EXPECT_EQ(a.family, b.family);
  EXPECT_EQ(a.default_vertices, b.default_vertices);
  ASSERT_EQ(a.edges.size(), b.edges.size());
  for (std::size_t i = 0; i < a.edges.size(); ++i) {
    EXPECT_EQ(a.edges[i].from, b.edges[i].from);
    EXPECT_EQ(a.edges[i].to, b.edges[i].to);
    EXPECT_EQ(a.edges[i].tile, b.edges[i].tile);
    EXPECT_TRUE(same_double(a.edges[i].cost, b.edges[i].cost));
    EXPECT_TRUE(same_double(a.edges[i].duration, b.edges[i].duration));
  }
  ASSERT_EQ(a.segments.size(), b.segments.size());
  for (std::size_t i = 0; i < a.segments.size(); ++i) {
    const auto &s = a.segments[i], &t = b.segments[i];
    ASSERT_EQ(s.dim(), t.dim());
    ASSERT_EQ(s.num_coeffs(), t.num_coeffs());
    EXPECT_TRUE(same_double(s.duration(), t.duration()));
    for (int ax = 0; ax < s.dim(); ++ax)
      for (int k = 0; k < s.num_coeffs(); ++k) EXPECT_TRUE(same_double(s.coeff(ax, k), t.coeff(ax, k)));
  }
  EXPECT_EQ(a.origin, b.origin);
  EXPECT_EQ(a.unsearchable_reason, b.unsearchable_reason);
}

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("canopy_io_test_" + std::to_string(::getpid()) + "_" + name)).string();
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void spit(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::uint64_t fnv(const std::string& s, std::size_t n) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(s[i]);
    h *= 0x100000001b3ull;
  }
  return h;
}

/// Pieces of a file, to forge consistent-looking but wrong ones.
struct Pieces {
  std::uint32_t version;
  json header;
  std::string payload;
};

Pieces split(const std::string& bytes) {
  Pieces p;
  std::memcpy(&p.version, bytes.data() + 8, 4);
  std::uint32_t hlen;
  std::memcpy(&hlen, bytes.data() + 12, 4);
  p.header = json::parse(bytes.substr(16, hlen));
  p.payload = bytes.substr(16 + hlen, bytes.size() - 16 - hlen - 8);
  return p;
}

std::string join(const Pieces& p) {
  std::string h = p.header.dump();
  std::string out = "CANOPYLT";
  auto u32 = [&](std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>(v >> (8 * i)));
  };
  u32(p.version);
  u32(static_cast<std::uint32_t>(h.size()));
  out += h + p.payload;
  const auto c = fnv(out, out.size());
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>(c >> (8 * i)));
  return out;
}

std::string parse_error(const std::string& bytes) {
  try {
    parse_lattice(bytes, "forged.lattice");
  } catch (const FormatError& e) {
    EXPECT_EQ(e.file(), "forged.lattice");
    return e.what();
  }
  ADD_FAILURE() << "parse_lattice accepted a bad file";
  return "";
}

struct Case {
  int d, q;
  bool polys, inf;
};

class RoundTrip : public ::testing::TestWithParam<Case> {};

TEST_P(RoundTrip, EveryFieldSurvivesAndBytesAreIdentical) {
  const auto c = GetParam();
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const Lattice L = make_lattice(c.d, c.q, c.polys, c.inf, seed);
    const std::string bytes = serialize_lattice(L);
    const Lattice back = parse_lattice(bytes, "mem");
    expect_equal(L, back);
    EXPECT_EQ(serialize_lattice(back), bytes) << "rewrite must give identical bytes";
    EXPECT_EQ(serialize_lattice(L), bytes) << "serialisation must be deterministic";

    const std::string path = temp_path("rt.lattice");
    write_lattice(L, path);
    EXPECT_EQ(slurp(path), bytes);
    EXPECT_EQ(detect_lattice_format(path), LatticeFileFormat::canopy);
    const Lattice from_file = read_lattice(path);
    expect_equal(L, from_file);
    write_lattice(from_file, path);
    EXPECT_EQ(slurp(path), bytes);
    std::filesystem::remove(path);
  }
}

INSTANTIATE_TEST_SUITE_P(Lattices, RoundTrip,
                         ::testing::Values(Case{2, 2, false, false}, Case{2, 2, true, true}, Case{2, 3, true, false},
                                           Case{2, 3, false, true}, Case{3, 2, true, false}, Case{3, 3, true, true},
                                           Case{3, 3, false, false}));

TEST(LatticeFile, HeaderIsReadableJsonWithEveryParameter) {
  const Lattice L = make_lattice(3, 3, true, true, 2);
  const std::string bytes = serialize_lattice(L);
  ASSERT_EQ(bytes.substr(0, 8), "CANOPYLT");
  const Pieces p = split(bytes);
  EXPECT_EQ(p.version, kLatticeFormatVersion);
  for (const char* key : {"format", "format_version", "software_version", "dim", "order", "limits", "rho", "max_duration",
                          "pmax", "tiled", "dispersion_definition", "samples", "seed", "edge_factor", "vertices", "edges",
                          "family", "polynomials", "dispersion"})
    EXPECT_TRUE(p.header.contains(key)) << key;
  EXPECT_EQ(p.header["seed"].get<std::uint64_t>(), 0xfedcba9876543210ull);
  EXPECT_TRUE(p.header["limits"]["jmax"].is_null()) << "infinity is written as null";
  EXPECT_EQ(p.header["vertices"].get<int>(), 12);
}

TEST(LatticeFile, PolynomialsCanBeLeftOut) {
  const Lattice L = make_lattice(2, 3, true, false, 3);
  LatticeWriteOptions opt;
  opt.store_polynomials = false;
  const std::string without = serialize_lattice(L, opt);
  const std::string with = serialize_lattice(L);
  EXPECT_LT(without.size(), with.size());
  const Lattice back = parse_lattice(without);
  EXPECT_TRUE(back.segments.empty());
  EXPECT_EQ(back.edges.size(), L.edges.size());
  EXPECT_FALSE(split(without).header["polynomials"].get<bool>());
}

TEST(LatticeFile, EmptyLatticeRoundTrips) {
  Lattice L;
  L.params.dynamics.limits = {1.0, 2.0, 3.0};
  const Lattice back = parse_lattice(serialize_lattice(L));
  EXPECT_TRUE(back.vertices.empty());
  EXPECT_TRUE(back.edges.empty());
}

TEST(LatticeFile, EveryFlippedByteIsDetected) {
  const Lattice L = make_lattice(2, 3, true, true, 1);
  const std::string bytes = serialize_lattice(L);
  std::mt19937_64 rng(42);
  std::uniform_int_distribution<std::size_t> pos(0, bytes.size() - 1);
  std::uniform_int_distribution<int> bit(0, 7);
  for (int trial = 0; trial < 300; ++trial) {
    std::string bad = bytes;
    const std::size_t at = trial < 40 ? static_cast<std::size_t>(trial) : pos(rng);  // all of the preamble too
    bad[at] = static_cast<char>(bad[at] ^ (1 << bit(rng)));
    EXPECT_THROW(parse_lattice(bad, "flipped"), FormatError) << "byte " << at;
  }
  std::string bad = bytes;
  bad[bytes.size() / 2] ^= 0x10;
  EXPECT_THAT(parse_error(bad), HasSubstr("checksum mismatch"));
}

TEST(LatticeFile, EveryTruncationIsDetected) {
  for (bool polys : {false, true}) {
    const std::string bytes = serialize_lattice(make_lattice(3, 2, polys, false, 1));
    for (std::size_t n = 0; n < bytes.size(); n += (n < 64 ? 1 : 7)) {
      const std::string msg = parse_error(bytes.substr(0, n));
      if (n == 0)
        EXPECT_THAT(msg, HasSubstr("empty"));
      else
        EXPECT_THAT(msg, HasSubstr("truncated")) << "at " << n << " of " << bytes.size();
    }
    EXPECT_THAT(parse_error(bytes.substr(0, bytes.size() - 1)), HasSubstr("truncated"));
    EXPECT_THAT(parse_error(bytes + "x"), HasSubstr("extra bytes"));
  }
}

TEST(LatticeFile, WrongMagicAndFutureVersionAreRejected) {
  const std::string bytes = serialize_lattice(make_lattice(2, 2, false, false, 1));
  std::string bad = bytes;
  bad[0] = 'X';
  EXPECT_THAT(parse_error(bad), HasSubstr("wrong magic"));
  EXPECT_THAT(parse_error("{\"hello\": 1}"), HasSubstr("wrong magic"));
  Pieces p = split(bytes);
  p.version = kLatticeFormatVersion + 1;
  const std::string msg = parse_error(join(p));
  EXPECT_THAT(msg, HasSubstr("format_version"));
  EXPECT_THAT(msg, HasSubstr("newer canopy"));
  p.version = 0;
  EXPECT_THAT(parse_error(join(p)), HasSubstr("unsupported format version 0"));
}

TEST(LatticeFile, InconsistentHeadersAreRejected) {
  const std::string bytes = serialize_lattice(make_lattice(2, 3, true, false, 1));
  auto forged = [&](auto&& edit) {
    Pieces p = split(bytes);
    edit(p);
    return parse_error(join(p));
  };
  // With polynomials the wrong counts make the reader meet garbage where a segment record should be.
  EXPECT_THAT(forged([](Pieces& p) { p.header["vertices"] = 13; }),
              ::testing::AnyOf(HasSubstr("counts that disagree"), HasSubstr("truncated")));
  EXPECT_THAT(forged([](Pieces& p) { p.header["edges"] = 1000; }), HasSubstr("truncated"));
  // Absurd counts are caught before anything is allocated for them.
  EXPECT_THAT(forged([](Pieces& p) { p.header["vertices"] = 4000000000ull; }), HasSubstr("truncated"));
  EXPECT_THAT(forged([](Pieces& p) { p.header["edges"] = 1ull << 39; }), HasSubstr("truncated"));
  EXPECT_THAT(forged([](Pieces& p) { p.header["edges"] = 1ull << 50; }), HasSubstr("out of range"));
  // Without, the sizes are exact.
  const std::string plain = serialize_lattice(make_lattice(2, 3, false, false, 1));
  auto forged_plain = [&](auto&& edit) {
    Pieces p = split(plain);
    edit(p);
    return parse_error(join(p));
  };
  EXPECT_THAT(forged_plain([](Pieces& p) { p.header["vertices"] = 13; }), HasSubstr("truncated"));
  EXPECT_THAT(forged_plain([](Pieces& p) { p.header["vertices"] = 11; }), HasSubstr("unexpected bytes"));
  EXPECT_THAT(forged_plain([](Pieces& p) { p.header["edges"] = 47; }), HasSubstr("unexpected bytes"));
  EXPECT_THAT(forged([](Pieces& p) { p.header.erase("rho"); }), HasSubstr("header.rho: missing"));
  EXPECT_THAT(forged([](Pieces& p) { p.header["rho"] = "ten"; }), HasSubstr("header.rho: not a number"));
  EXPECT_THAT(forged([](Pieces& p) { p.header["dispersion_definition"] = "sideways"; }),
              HasSubstr("header.dispersion_definition"));
  EXPECT_THAT(forged([](Pieces& p) { p.header["limits"]["vmax"] = -1.0; }), HasSubstr("header"));
  EXPECT_THAT(forged([](Pieces& p) { p.header["family"] = json::array({4, 99}); }), HasSubstr("family[1] = 99"));
  EXPECT_THAT(forged([](Pieces& p) { p.header["family"] = json::array({8, 4}); }), HasSubstr("ascending"));
  EXPECT_THAT(forged([](Pieces& p) { p.header["format_version"] = 7; }), HasSubstr("header.format_version"));
  EXPECT_THAT(forged([](Pieces& p) { p.header["dim"] = 4; }), HasSubstr("out of range"));
  EXPECT_THAT(forged([](Pieces& p) { p.header["limits"]["vmax"] = 0.1; }),
              HasSubstr("exceeds the limit"));
}

TEST(LatticeFile, BadContentIsRejectedWithWhatIsWrong) {
  const Lattice good = make_lattice(2, 3, false, false, 1);
  const std::size_t vbytes = good.vertices.size() * 6 * 8, dbytes = good.vertices.size() * 8;
  const std::string bytes = serialize_lattice(good);
  auto poke = [&](std::size_t offset, auto value) {
    Pieces p = split(bytes);
    std::memcpy(p.payload.data() + offset, &value, sizeof value);
    return parse_error(join(p));
  };
  // Vertex 1, position x is NaN; velocity x beyond vmax.
  EXPECT_THAT(poke(6 * 8, std::nan("")), HasSubstr("vertex 1: state is not finite"));
  EXPECT_THAT(poke(6 * 8 + 2 * 8, 9.0), HasSubstr("vertex 1: velocity"));
  EXPECT_THAT(poke(6 * 8, 4.5), HasSubstr("outside [-pmax, pmax]"));
  // Dispersion NaN / negative; +inf is fine.
  EXPECT_THAT(poke(vbytes + 8, std::nan("")), HasSubstr("dispersion_list[1]"));
  EXPECT_THAT(poke(vbytes + 8, -1.0), HasSubstr("dispersion_list[1]"));
  EXPECT_NO_THROW({
    Pieces p = split(bytes);
    const double inf = kInf;
    std::memcpy(p.payload.data() + vbytes, &inf, 8);
    parse_lattice(join(p));
  });
  // Edge 0: to-vertex 99 (absent), tile component 2, NaN cost.
  const std::size_t e0 = vbytes + dbytes;
  EXPECT_THAT(poke(e0 + 4, std::uint32_t{99}), HasSubstr("names a vertex out of range"));
  EXPECT_THAT(poke(e0 + 8, std::int8_t{2}), HasSubstr("tile component 2"));
  EXPECT_THAT(poke(e0 + 11, std::nan("")), HasSubstr("cost"));
  EXPECT_THAT(poke(e0 + 19, -kInf), HasSubstr("duration"));
}

TEST(LatticeFile, WriterRefusesInconsistentLattices) {
  Lattice L = make_lattice(2, 2, true, false, 1);
  L.dispersion_list.pop_back();
  EXPECT_THROW(serialize_lattice(L), InvalidArgument);
  L = make_lattice(2, 2, true, false, 1);
  L.segments.pop_back();
  EXPECT_THROW(serialize_lattice(L), InvalidArgument);
  L = make_lattice(2, 2, true, false, 1);
  L.edges[3].from = 12;
  EXPECT_THROW(serialize_lattice(L), InvalidArgument);
  L = make_lattice(2, 2, true, false, 2);  // untiled
  L.edges[0].tile = {1, 0, 0};
  EXPECT_THROW(serialize_lattice(L), InvalidArgument);
  L = make_lattice(2, 2, true, false, 1);
  L.vertices[2] = State(3, 2);
  EXPECT_THROW(serialize_lattice(L), InvalidArgument);
  L = make_lattice(2, 2, true, false, 1);
  L.segments[1].coeff(0, 1) = std::nan("");
  EXPECT_THROW(serialize_lattice(L), InvalidArgument);
}

TEST(LatticeFile, DetectionAndUnreadableFiles) {
  const std::string dir = temp_path("detect");
  std::filesystem::create_directories(dir);
  spit(dir + "/a.json", "  \n{\"vertices\": []}");
  spit(dir + "/b.txt", "hello");
  spit(dir + "/empty", "");
  EXPECT_EQ(detect_lattice_format(dir + "/a.json"), LatticeFileFormat::authors_json);
  EXPECT_EQ(detect_lattice_format(dir + "/b.txt"), LatticeFileFormat::unknown);
  try {
    read_lattice(dir + "/b.txt");
    ADD_FAILURE();
  } catch (const FormatError& e) {
    EXPECT_THAT(e.what(), HasSubstr("b.txt"));
    EXPECT_THAT(e.what(), HasSubstr("not a lattice file"));
  }
  EXPECT_THROW(read_lattice(dir + "/empty"), FormatError);
  EXPECT_THROW(read_lattice(dir + "/missing"), FormatError);
  EXPECT_THROW(detect_lattice_format(dir + "/missing"), FormatError);
  EXPECT_THROW(write_lattice(make_lattice(2, 2, false, false), dir + "/no/such/dir/x.lattice"), FormatError);
  std::filesystem::remove_all(dir);
}


TEST(LatticeFile, DefaultMemberSurvivesAndMustBeAFamilyMember) {
  Lattice L = make_lattice(2, 3, true, false, 1);
  ASSERT_GE(L.family.size(), 2u);
  const std::size_t middle = L.default_member();
  L.default_vertices = L.family.back();
  EXPECT_NE(L.default_member(), middle) << "the test needs a default other than the middle member";
  const Lattice back = parse_lattice(serialize_lattice(L));
  EXPECT_EQ(back.default_vertices, L.family.back());
  EXPECT_EQ(back.default_member(), L.family.back());
  EXPECT_EQ(split(serialize_lattice(L)).header["default_member"].get<std::uint32_t>(), L.family.back());
  L.default_vertices = L.family.back() + 1;  // no member
  EXPECT_THROW(serialize_lattice(L), InvalidArgument);
  L.default_vertices = 0;
  EXPECT_FALSE(split(serialize_lattice(L)).header.contains("default_member")) << "0 (the middle member) is not written";
}

}  // namespace
}  // namespace canopy
