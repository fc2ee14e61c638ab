// Stage 5 of a pressure step: what a simulation records (seed §2.6–2.7, §3.3, Figs. 8–10;
// docs/physics.md § observables): saturation, the strain of the whole top surface and of the
// laser lines, porosity, cracks, particle speeds, the layers of a coated sample, and the
// optional flow observables (permeability, tortuosity, inter-aggregate section area).
#include <cmath>
#include <limits>

#include "run_context.hpp"

namespace drilos::core::run {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double log_strain(double h, double h0) { return std::isfinite(h) && h0 > 0.0 ? std::log(h0 / h) : kNaN; }

// Layers of a coated sample: strains, slab saturation, stress across the interface.
void observe_layers(Context& c, StepRecord& r) {
  r.strain_slab = r.strain_interface = r.strain_matrix = kNaN;
  r.saturation_slab = r.interface_stress = kNaN;
  if (!c.layers.present) return;
  const double floor = c.packing.box_lo.z();
  const LayerHeights h = layer_heights(c.positions(), c.packing.material, c.layers.interface, floor, r.height);
  r.strain_slab = log_strain(h.slab, c.layers.h0[0]);
  r.strain_interface = log_strain(h.interface, c.layers.h0[1]);
  r.strain_matrix = log_strain(h.matrix, c.layers.h0[2]);
  // Saturation of the pores whose centre lies in the slab
  const double slab_top = floor + h.slab;
  double water = 0.0, total = 0.0;
  for (std::int32_t p = 0; p < c.net.n_pores(); ++p) {
    const auto k = static_cast<std::size_t>(p);
    if (c.net.pore_centre[k].z() >= slab_top) continue;
    total += c.net.pore_volume[k];
    if (c.ds.phase[k] == kWater) water += c.net.pore_volume[k];
  }
  r.saturation_slab = total > 0.0 ? water / total : kNaN;
  // Vertical force carried by the coating–matrix contacts, per unit box area
  if (c.s.rigid) return;
  const Contacts& ct = c.state.contacts;
  double fz = 0.0;
  for (std::size_t k = 0; k < ct.size(); ++k) {
    if (!(ct.flags[k] & kTouching)) continue;
    const auto i = static_cast<std::size_t>(ct.i[k]), j = static_cast<std::size_t>(ct.j[k]);
    if ((c.packing.material[i] == kCoating) != (c.packing.material[j] == kCoating)) fz += std::abs(ct.force[k].z());
  }
  const Vec3 span = c.packing.box_hi - c.packing.box_lo;
  r.interface_stress = fz / (span.x() * span.y());
}

}  // namespace

void mark_attached(Context& c) {
  const std::size_t n = c.packing.size();
  // Before the first DEM step (rigid runs, or no settling) the packing is the sample as given
  const bool all = c.s.rigid || c.state.step == 0;
  c.attached.assign(n, all ? 1 : 0);
  if (all) return;
  const auto& x = c.state.position;
  const auto& r = c.packing.radius;
  // At rest (not in free flight: it would not cross its own radius within 1000 time steps)
  // and touching no side wall: a grain held by nothing but a side wall is not the sample
  for (std::size_t i = 0; i < n; ++i) {
    bool on_side = false;
    for (int w = 0; w < 4; ++w) {
      const Wall& wall = c.state.walls[static_cast<std::size_t>(w)];
      const double inward = (w % 2 == 0) ? 1.0 : -1.0;
      if (wall.mode != WallMode::kOff && r[i] - inward * (x[i][w / 2] - wall.position_m) > 0.0) on_side = true;
    }
    c.attached[i] = !on_side && c.state.velocity[i].norm() * 1000.0 * c.state.dt_s < r[i] ? 1 : 0;
  }
  // Touching another grain, or resting on the bottom wall
  const Contacts& ct = c.state.contacts;
  for (std::size_t k = 0; k < ct.flags.size(); ++k)
    if (ct.flags[k] & kTouching)
      c.attached[static_cast<std::size_t>(ct.i[k])] = c.attached[static_cast<std::size_t>(ct.j[k])] = 1;
  const Wall& floor = c.state.walls[kFaceZmin];
  if (floor.mode != WallMode::kOff)
    for (std::size_t i = 0; i < n; ++i)
      if (x[i].z() - r[i] <= floor.position_m + 1e-9 * r[i]) c.attached[i] = 1;
}

void surface_heights(Context& c, double& surface, double& laser) {
  mark_attached(c);
  Vec3 lo, hi;
  network_box(c, lo, hi);
  hi.z() = c.packing.box_hi.z();
  SurfaceGridSettings gs;
  gs.n = c.s.surface_grid;
  gs.fraction = c.s.surface_fraction;
  SurfaceGrid grid;
  surface_grid(c.positions(), c.packing.radius, c.attached, lo, hi, gs, grid);
  surface = grid.mean_height;
  const observe::Particles parts{c.positions(), c.packing.radius, c.packing.aggregate, c.packing.material,
                                 c.attached};
  laser = c.observer.height(parts, lo, hi, c.s.laser_points, c.s.laser_lines);
}

void observe_stage(Context& c, StepRecord& r) {
  const auto t0 = Clock::now();
  const SimulationSettings& s = c.s;
  r.pc = c.ds.pc;
  // Saturation and trapped water
  r.saturation = saturation(c.net, c.ds, s.drainage);
  r.n_trapped_water = 0;
  for (std::size_t p = 0; p < c.ds.phase.size(); ++p)
    r.n_trapped_water += c.ds.phase[p] == kWater && c.ds.trapped[p] ? 1 : 0;
  r.n_textural_pores = c.textural_count.pores;
  r.n_textural_throats = c.textural_count.throats;
  // Heights and strains (seed Eq. 7): the configured observable drives `strain`
  double h_surface = 0.0, h_laser = 0.0;
  surface_heights(c, h_surface, h_laser);
  r.strain_surface = log_strain(h_surface, c.h0_surface);
  r.strain_laser = log_strain(h_laser, c.h0_laser);
  const bool laser = s.strain == StrainObservable::kLaser;
  r.height = laser ? h_laser : h_surface;
  r.strain = laser ? r.strain_laser : r.strain_surface;
  // Porosity below the surface and the flow observables
  Vec3 lo, hi;
  network_box(c, lo, hi);
  const observe::Particles parts{c.positions(), c.packing.radius, c.packing.aggregate, c.packing.material,
                                 c.attached};
  observe::Settings os;
  os.top_height = r.height;
  os.permeability = s.permeability;
  os.tortuosity = s.tortuosity;
  os.section = s.section;
  os.section_pixel = s.section_pixel_m;
  os.section_z = c.section_z;
  os.particle_density = s.materials[kMatrix].density_kg_m3;
  const observe::Result ob = c.observer.observe(parts, observe::pores_of(c.net, c.ds.phase), lo, hi, os);
  r.porosity = ob.porosity;
  r.permeability = ob.permeability;
  r.tortuosity = ob.tortuosity;
  r.section_inter_area = ob.section_inter_area;
  observe_layers(c, r);
  // Cracks of this step, cumulative from the settling on
  if (!s.rigid) {
    c.cracks.update(c.state.cracks);
    for (int mode = 0; mode < 2; ++mode)
      for (int mat = 0; mat < 2; ++mat)
        r.cracks_new[static_cast<std::size_t>(2 * mode + mat)] =
            c.cracks.step.count[static_cast<std::size_t>(mode)][static_cast<std::size_t>(mat)];
    r.crack_area_new = c.cracks.step.area;
  }
  const StepRecord* prev = c.records.empty() ? nullptr : &c.records.back();
  for (std::size_t m = 0; m < 4; ++m)
    r.cracks_cum[m] = (prev ? prev->cracks_cum[m] : c.meta.settle_cracks[m]) + r.cracks_new[m];
  r.crack_area_cum = (prev ? prev->crack_area_cum : c.meta.settle_crack_area) + r.crack_area_new;
  // Particle speeds over the step's DEM samples
  r.speed_mean = c.speeds.mean;
  r.speed_std = c.speeds.stddev();
  r.t_observe += seconds_since(t0);
}

}  // namespace drilos::core::run
