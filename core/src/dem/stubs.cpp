// Temporary stubs: the API compiles and links while the engine is written.
#include "drilos/base/error.hpp"
#include "drilos/core/dem.hpp"

namespace drilos::core {
namespace {
[[noreturn]] void todo(const char* what) { throw Error(std::string("dem: ") + what + " not implemented yet"); }
}  // namespace
Model make_model(const Packing&, std::vector<MaterialParams>, const DemSettings&) { todo("make_model"); }
State make_state(const Model&, const Packing&) { todo("make_state"); }
void step(const Model&, State&) { todo("step"); }
void steps(const Model&, State&, std::int64_t) { todo("steps"); }
void update_neighbours(const Model&, State&, bool) { todo("update_neighbours"); }
void contact_forces(const Model&, State&) { todo("contact_forces"); }
void integrate(const Model&, State&) { todo("integrate"); }
void apply_walls(const Model&, State&) { todo("apply_walls"); }
EquilibriumReport equilibrate(const Model&, State&, const EquilibriumSettings&) { todo("equilibrate"); }
double critical_time_step(const Model&, const State&) { todo("critical_time_step"); }
double unbalanced_force_ratio(const Model&, const State&) { todo("unbalanced_force_ratio"); }
Energies energies(const Model&, const State&) { todo("energies"); }
std::uint64_t state_hash(const State&) { todo("state_hash"); }
std::size_t n_intact_bonds(const State&) { todo("n_intact_bonds"); }
double weibull_strength_factor(Rng&, double) { todo("weibull_strength_factor"); }
std::vector<PackingBond> find_bond_pairs(const Packing&, double, std::uint64_t, double) { todo("find_bond_pairs"); }
void save_state(const State&, const std::filesystem::path&, const std::string&) { todo("save_state"); }
State load_state(const Model&, const std::filesystem::path&, const std::string&) { todo("load_state"); }
void save_state(const State&, h5::File&, const std::string&) { todo("save_state"); }
State load_state(const Model&, const h5::File&, const std::string&) { todo("load_state"); }
}  // namespace drilos::core
