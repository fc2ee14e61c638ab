#pragma once
// The one door through which a drainage run reads its packing: packing.h5 (drilos-pack) or
// a text packing "x y z r [material [aggregate]]" [m] with a given or inferred box, read by
// the packing module (packing.hpp: read_packing_h5, read_packing_text), then checked
// (check_packing_geometry).
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "drilos/core/packing_data.hpp"

namespace drilos::core {

// Reads a packing; `box` overrides (text) or is required to match nothing (h5 keeps its
// own box unless `box` is given). Without `box`, a text packing's box is the bounding box
// of its spheres. Throws drilos::Error naming the file and line on bad input.
Packing load_packing(const std::filesystem::path& path,
                     std::optional<std::pair<Vec3, Vec3>> box = std::nullopt);

// Geometry checks of a packing read from `file`: finite centres and radii, every centre
// inside the box, no sphere wider than the box, no two spheres on one centre (each a named
// drilos::Error). Returns warnings, e.g. radii outside the grain sizes of soils in SI
// metres (a packing in millimetres). load_packing runs it and prints the warnings.
std::vector<std::string> check_packing_geometry(const Packing& p, const std::string& file);

// FNV-1a of the file's bytes as 16 hex digits (provenance, resume checks).
std::string file_hash(const std::filesystem::path& path);

}  // namespace drilos::core
