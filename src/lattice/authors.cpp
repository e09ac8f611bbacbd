// The authors' JSON lattices (docs/formats.md, "Authors' JSON lattices (import)").
#include "canopy/lattice/io.hpp"

namespace canopy {

Lattice import_authors_lattice(const std::string& path, AuthorsImportReport* /*report*/) {
  throw FormatError(path, "", "the authors' JSON importer is not implemented yet");
}

std::string authors_report_json(const AuthorsImportReport&) { return "{}"; }
std::string authors_report_text(const AuthorsImportReport&) { return ""; }

}  // namespace canopy
