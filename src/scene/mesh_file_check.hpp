#pragma once
// A mesh file's bytes, checked before OpenMesh reads them, for what its
// readers get wrong without an error (OpenMesh 9, measured):
//  - an ASCII coordinate that does not parse as a float ("nan", "inf",
//    "1e39", "0x10", "1.5e3x"): the vertex is skipped, every later vertex
//    index shifts by one, and faces come out wrong or are dropped;
//  - element counts that the file cannot hold: the readers reserve them
//    first, so a 40-byte OFF file declaring 1e9 vertices asks for gigabytes;
//  - binary STL with NaN coordinates (its reader merges vertices by ordering
//    their positions, which NaN breaks);
//  - OBJ faces without a vertex index (its reader aborts on an assert());
//  - PLY header lines it does not expect: its reader loops forever on a
//    format line without a version number ("format ascii x") or a count that
//    is not a number ("element vertex x"), and crashes on a property line
//    before any element or without a name (found by fuzz/; the PLY header is
//    therefore checked line by line against the format).
// It returns the counts the file declares, so that a vertex or face that
// OpenMesh drops anyway is an error after reading (mesh_file.cpp).

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/types.hpp"

namespace radfmm {

struct DeclaredMeshCounts {
  std::optional<Index> vertices;  // none for STL: its reader merges equal vertices
  Index faces = 0;
  // OBJ "mtllib" names, which OpenMesh opens beside the OBJ file and reads
  // to the end: "mtllib ../../dev/zero" never ends (mesh_file.cpp refuses a
  // name that is there but not a regular file)
  std::vector<std::string> materialFiles;
};

// `format`: "obj", "off", "ply" or "stl". Throws InputError with the problem
// and, for text, its line: "line 3: coordinate 'nan' is not a finite decimal
// number".
DeclaredMeshCounts checkMeshFileBytes(std::string_view bytes, std::string_view format);

}  // namespace radfmm
