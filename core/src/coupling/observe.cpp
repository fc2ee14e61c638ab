// Adapter from the coupling to the observables module (see observe.hpp).
#include "observe.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "drilos/base/error.hpp"

#include "drilos/core/observables.hpp"

namespace drilos::core::observe {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();


struct Observer::Impl {
  LaserLine line;
  std::vector<Vec3> surface_position;  // the grains of Particles::surface, reused
  std::vector<double> surface_radius;
  PermeabilityWorkspaceHandle permeability;
  TortuosityWorkspace tortuosity;
  SectionWorkspace section;
};

Observer::Observer() : impl_(std::make_unique<Impl>()) {}
Observer::~Observer() = default;

double Observer::height(const Particles& p, const Vec3& lo, const Vec3& hi, int n_points, int n_lines) {
  std::span<const Vec3> position = p.position;
  std::span<const double> radius = p.radius;
  if (!p.surface.empty()) {
    impl_->surface_position.clear();
    impl_->surface_radius.clear();
    for (std::size_t i = 0; i < p.radius.size(); ++i)
      if (p.surface[i]) {
        impl_->surface_position.push_back(p.position[i]);
        impl_->surface_radius.push_back(p.radius[i]);
      }
    position = impl_->surface_position;
    radius = impl_->surface_radius;
  }
  LaserLineSettings ls;
  ls.n_points = n_points;
  if (n_lines <= 1) {
    laser_line(position, radius, lo, hi, ls, impl_->line);
    return impl_->line.mean_height;
  }
  // Mean over the points of every line that hit a grain (a line over a gap adds nothing)
  ls.allow_empty = true;
  double sum = 0.0;
  std::int64_t hits = 0;
  for (int j = 0; j < n_lines; ++j) {
    ls.offset = lo.y() + (j + 0.5) * (hi.y() - lo.y()) / n_lines;
    laser_line(position, radius, lo, hi, ls, impl_->line);
    if (impl_->line.n_hits == 0) continue;
    sum += impl_->line.mean_height * impl_->line.n_hits;
    hits += impl_->line.n_hits;
  }
  require(hits > 0, "laser: none of " + std::to_string(n_lines) +
                        " parallel lines hits a sphere, expected a surface under them");
  return sum / static_cast<double>(hits);
}

namespace {
FlowGraph graph_view(const Pores& pores) {
  FlowGraph g;
  g.pore_centre = pores.centre;
  g.pore_volume = pores.volume;
  g.pore_faces = pores.faces;
  g.throat_pores = pores.throat_pores;
  g.throat_radius = pores.throat_radius;
  g.throat_area = pores.throat_area;
  return g;
}
}  // namespace

Result Observer::observe(const Particles& p, const Pores& pores, const Vec3& lo, const Vec3& hi,
                         const Settings& s) {
  Result r;
  // Porosity of the box below the surface (spheres clipped at its faces)
  Vec3 top = hi;
  top.z() = s.top_height;
  r.porosity = porosity_in_box(p.position, p.radius, lo, top, s.particle_density).porosity;
  const FlowGraph g = graph_view(pores);
  // Vertical permeability of the water-filled network (Poiseuille throats)
  r.permeability = kNaN;
  if (s.permeability) {
    const AxisFlow f = directional_permeability(g, pores.water, 2, lo, hi, PermeabilitySettings{},
                                                impl_->permeability);
    r.permeability = f.permeability;
  }
  // Geometric tortuosity of the pore space, top to bottom
  r.tortuosity = kNaN;
  if (s.tortuosity) {
    const TortuosityResult t = geometric_tortuosity(g, {}, 2, lo, hi, impl_->tortuosity);
    r.tortuosity = t.connected ? t.tortuosity : kNaN;
  }
  // Inter-aggregate pore area on the fixed section
  r.section_inter_area = kNaN;
  if (s.section) {
    SectionSettings ss;
    ss.z = s.section_z;
    ss.pixel = s.section_pixel;
    r.section_inter_area =
        section_pore_area(p.position, p.radius, p.aggregate, p.material, lo, hi, ss, impl_->section)
            .inter_area;
  }
  return r;
}

std::array<std::int64_t, 4> throat_classes(std::span<const double> throat_radius) {
  std::array<std::int64_t, 4> c{};
  for (const double r : throat_radius)
    if (r > 0.0) ++c[static_cast<std::size_t>(throat_class(r))];
  return c;
}

Pores pores_of(const PoreNetwork& net, const std::vector<std::uint8_t>& phase) {
  Pores p;
  p.centre = net.pore_centre;
  p.volume = net.pore_volume;
  p.faces = net.pore_faces;
  p.throat_pores = net.throat_pores;
  p.throat_radius = net.throat_radius;
  p.throat_area = net.throat_area;
  p.water = phase;  // kWater = 1, kAir = 0
  return p;
}

void write_frames(const std::string& particles_path, const std::string& pores_path,
                  const Particles& p, std::span<const Vec3> displacement,
                  std::span<const Vec3> force, std::span<const std::int32_t> broken_bonds,
                  const Pores& pores) {
  ParticleFrame f;
  f.position = p.position;
  f.radius = p.radius;
  f.displacement = displacement;
  f.force = force;
  f.broken_bonds = broken_bonds;
  write_particles_vtp(particles_path, f);
  write_pores_vtp(pores_path, pores.centre, pores.volume, pores.water);
}



}  // namespace drilos::core::observe
