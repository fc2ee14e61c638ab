#pragma once
// The one door through which a drainage run reads its packing: packing.h5 (drilos-pack) or
// a text packing "x y z r [material]" [m] with a given or inferred box; forwards to the
// packing module (packing.hpp: read_packing_h5, read_packing_text).
#include <filesystem>
#include <optional>
#include <string>
#include <utility>

#include "drilos/core/packing_data.hpp"

namespace drilos::core {

// Reads a packing; `box` overrides (text) or is required to match nothing (h5 keeps its
// own box unless `box` is given). Without `box`, a text packing's box is the bounding box
// of its spheres. Throws drilos::Error naming the file and line on bad input.
Packing load_packing(const std::filesystem::path& path,
                     std::optional<std::pair<Vec3, Vec3>> box = std::nullopt);

// FNV-1a of the file's bytes as 16 hex digits (provenance, resume checks).
std::string file_hash(const std::filesystem::path& path);

}  // namespace drilos::core
