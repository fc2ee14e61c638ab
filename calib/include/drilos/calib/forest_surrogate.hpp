#pragma once
// The random forest (drilos::ml::Forest) as an inversion surrogate: its input and output
// names, and one-point prediction (no allocation, thread-safe) as the callable.
#include <filesystem>
#include <memory>

#include "drilos/calib/inversion.hpp"
#include "drilos/ml/forest.hpp"

namespace drilos::calib {

// The surrogate shares ownership of the forest.
Surrogate forest_surrogate(std::shared_ptr<const ml::Forest> forest, const std::string& source);
// Loads a forest file (HDF5, drilos-train's output) and wraps it.
Surrogate load_forest_surrogate(const std::filesystem::path& path);

}  // namespace drilos::calib
