// `canopy lattice import AUTHORS.json -o FILE [--json]`: converts the authors' JSON lattice
// to canopy's lattice file and prints what the importer found (docs/formats.md).
#include <cstdio>
#include <fmt/format.h>
#include <memory>

#include "canopy/lattice/io.hpp"
#include "command.hpp"

namespace canopy::cli {
namespace {

/// The `lattice` parent (created by cmd_lattice.cpp, whose key sorts first); created here
/// only if that file is absent from the build.
CLI::App* lattice_parent(CLI::App& app) {
  for (auto* sub : app.get_subcommands([](CLI::App* s) { return s->get_name() == "lattice"; })) return sub;
  auto* lattice = app.add_subcommand("lattice", "minimum-dispersion lattices");
  lattice->require_subcommand(1);
  return lattice;
}

const Registration reg("lattice~import", [](CLI::App& app) {
  struct Opt {
    std::string input, out;
    bool json_out = false, drop = false, no_polys = false;
  };
  auto o = std::make_shared<Opt>();
  auto* c = lattice_parent(app)->add_subcommand(
      "import", "convert an authors' JSON lattice (ljarin/dispersion_motion_planning) to a canopy lattice file, reporting what it holds");
  c->add_option("input", o->input, "the authors' JSON lattice")->required();
  c->add_option("-o,--output", o->out, "canopy lattice file to write")->required();
  c->add_flag("--json", o->json_out, "print the import report as JSON");
  c->add_flag("--drop-infeasible", o->drop, "drop edges whose polynomial breaks the file's own limits (default: keep and count)");
  c->add_flag("--no-polynomials", o->no_polys, "do not store the polynomials in the file");
  c->callback([o] {
    if (detect_lattice_format(o->input) == LatticeFileFormat::canopy)
      throw FormatError(o->input, "", "already a canopy lattice file (nothing to import)");
    AuthorsImportOptions opt;
    opt.drop_limit_violations = o->drop;
    AuthorsImportReport report;
    const Lattice lattice = import_authors_lattice(o->input, opt, &report);
    LatticeWriteOptions wopt;
    wopt.store_polynomials = !o->no_polys;
    write_lattice(lattice, o->out, wopt);
    if (o->json_out) {
      std::printf("%s\n", authors_report_json(report).c_str());
    } else {
      std::printf("%s", authors_report_text(report).c_str());
      std::printf("wrote %s (%zu vertices, %zu edges%s)\n", o->out.c_str(), lattice.vertices.size(), lattice.edges.size(),
                  lattice.segments.empty() || o->no_polys ? "" : ", with polynomials");
    }
  });
});

}  // namespace
}  // namespace canopy::cli
