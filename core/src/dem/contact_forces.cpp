// Stage 2 of a step: contact forces (JCFpm cohesive-frictional law, Scholtès & Donzé
// 2012; PHYSICS.md §2), wall contacts, external forces and gravity.
//
// Pass 1 (particles i in parallel) evaluates each pair (i, j) of the Verlet list once,
// stores the force on j and the torque on j in the contact, and sums the reactions on i in
// registers. Pass 2 (particles p in parallel) adds the forces of the pairs where p is j, in
// the fixed order of the transposed index, then external forces and gravity. No atomics,
// and every sum runs in an order that does not depend on the number of threads.
//
// Sign conventions: n = (x_j − x_i) / |x_j − x_i|; penetration δ = R_i + R_j − |x_j − x_i|;
// D = δ − δ0 (δ0 the rest penetration: the initial one for bonds, YADE's initD); the
// normal force on j is Fn n with Fn = kn D (compression > 0: j pushed away from i); the
// shear force on j is Fs.
#include <algorithm>
#include <cmath>

#include "dem/dem_internal.hpp"

namespace drilos::core {
namespace {

struct ActiveWall {
  int index, axis;
  double inward, position;
};

}  // namespace

void contact_forces(const Model& model, State& s) {
  using namespace detail;
  const std::size_t n = model.n_particles;
  const std::size_t nb = n_blocks(n);
  const int nt = thread_count(model);
  const double dt = s.dt_s;
  Contacts& c = s.contacts;
  const std::size_t nm = model.materials.size();

  // Per-step constants: the active walls
  ActiveWall walls[6];
  int n_walls = 0;
  for (int w = 0; w < 6; ++w)
    if (s.walls[static_cast<std::size_t>(w)].mode != WallMode::kOff)
      walls[n_walls++] = {w, wall_axis(w), wall_inward(w), s.walls[static_cast<std::size_t>(w)].position_m};

  // Raw views of the hot arrays
  const Vec3* x = s.position.data();
  const Vec3* v = s.velocity.data();
  const Vec3* omega = s.angular_velocity.data();
  Vec3* force = s.force.data();
  Vec3* torque = s.torque.data();
  const double* radius = model.radius.data();
  const std::int32_t* material = model.material.data();
  const std::int32_t* offset = c.offset.data();
  const std::int32_t* cj = c.j.data();
  const std::int32_t* cbond = c.bond.data();
  std::uint8_t* flags = c.flags.data();
  Vec3* shear = c.shear_force.data();
  double* rest = c.rest_penetration.data();
  const double* kn = c.kn.data();
  const double* ks = c.ks.data();
  double* fn_out = c.normal_force.data();
  Vec3* f_out = c.force.data();
  Vec3* t_out = c.torque_j.data();
  const double* tan_fric = model.pair_tan_friction.data();
  const double* tan_res = model.pair_tan_residual.data();
  const double* bond_fn_max = model.bond_tensile_force.data();
  const double* bond_fs_coh = model.bond_cohesion_force.data();
  std::uint8_t* bond_broken = s.bond_broken.data();
  double* bond_rest = s.bond_rest_penetration.data();
  const bool rebond = model.settings.rebond;
  // Per-block partials: [w * 4 + 0..3] wall force, stiffness, energy, count; [24] breaks
  constexpr std::size_t kStride = 32;
  double* blk = s.scratch_block.data();

  // Pass 1: pairs (i, j) by i, reactions on i, walls
#pragma omp parallel for num_threads(nt) schedule(static)
  for (std::size_t b = 0; b < nb; ++b) {
    double* part = blk + b * kStride;
    std::fill(part, part + kStride, 0.0);
    const std::size_t p_end = std::min(n, (b + 1) * kBlock);
    for (std::size_t i = b * kBlock; i < p_end; ++i) {
      const Vec3 xi = x[i], vi = v[i], wi = omega[i];
      const double ri = radius[i];
      const std::size_t row = static_cast<std::size_t>(material[i]) * nm;
      Vec3 fi = Vec3::Zero(), ti = Vec3::Zero();
      for (std::int32_t kk = offset[i]; kk < offset[i + 1]; ++kk) {
        const auto k = static_cast<std::size_t>(kk);
        const auto j = static_cast<std::size_t>(cj[k]);
        const Vec3 d = x[j] - xi;
        const double dist2 = d.squaredNorm();
        const double rj = radius[j];
        const double rsum = ri + rj;
        std::uint8_t fl = flags[k];
        // Plain pair apart: no contact (a contact that just ended forgets its history)
        if (!(fl & (kBonded | kBrokenBond)) && dist2 >= rsum * rsum) {
          if (fl & kTouching) {
            flags[k] = static_cast<std::uint8_t>(fl & ~kTouching);
            shear[k] = Vec3::Zero();
            rest[k] = 0.0;
          }
          continue;
        }
        const double dist = std::sqrt(dist2);
        const Vec3 nrm = d * (1.0 / dist);
        const double pen = rsum - dist;
        double d_rest = rest[k];
        double big_d = pen - d_rest;  // D = δ − δ0
        const std::int32_t bond = cbond[k];
        // Re-bonding (optional): a broken bond whose spheres touch again, same strength
        if (rebond && !(fl & (kBonded | kBrokenBond)) && bond >= 0 && big_d > 0.0) {
          fl = static_cast<std::uint8_t>(kBonded | (fl & kTouching));
          bond_broken[bond] = 0;
          bond_rest[bond] = d_rest;
        }
        bool bonded = fl & kBonded;
        const double fn = kn[k] * big_d;  // Fn = kn D, compression > 0
        // Tensile break: −Fn > Fn,max = σt A (JCFpm)
        if (bonded && fn < 0.0 && -fn > bond_fn_max[bond]) {
          bonded = false;
          bond_broken[bond] = 1;
          fl = static_cast<std::uint8_t>((fl & ~kBonded) | kJustBrokeTensile);
          part[24] += 1.0;
        }
        // Not bonded and D < 0: no contact; the rest state relaxes to the current overlap
        // (≥ 0) so that a later contact starts without a force jump
        if (!bonded && big_d < 0.0) {
          flags[k] = static_cast<std::uint8_t>(fl & ~(kTouching | kBrokenBond));
          shear[k] = Vec3::Zero();
          rest[k] = pen > 0.0 ? pen : 0.0;
          continue;
        }
        // Shear force: previous force carried into the new tangent plane (projection that
        // keeps its magnitude) and turned with the mean spin about n, then the increment
        // −ks vt dt of the relative tangential velocity at the contact
        Vec3 fs = Vec3::Zero();
        if (fl & kTouching) {
          fs = shear[k];
          const double mag2 = fs.squaredNorm();
          if (mag2 > 0.0) {
            fs -= fs.dot(nrm) * nrm;
            const double proj2 = fs.squaredNorm();
            if (proj2 > 0.0) fs *= std::sqrt(mag2 / proj2);
            const double twist = 0.5 * dt * nrm.dot(wi + omega[j]);
            fs -= fs.cross(twist * nrm);
          }
        }
        const double arm_i = ri - 0.5 * pen, arm_j = rj - 0.5 * pen;  // centre → contact point
        const Vec3 vrel = (v[j] - vi) - (arm_i * wi + arm_j * omega[j]).cross(nrm);
        const Vec3 vt = vrel - vrel.dot(nrm) * nrm;
        fs -= (ks[k] * dt) * vt;
        // Mohr–Coulomb: |Fs| ≤ c A + Fn tan φ (bond), Fn tan φ (frictional)
        const std::size_t pair = row + static_cast<std::size_t>(material[j]);
        const double fs2 = fs.squaredNorm();
        if (bonded) {
          const double fs_max = bond_fs_coh[bond] + fn * tan_fric[pair];
          if (fs_max < 0.0 || fs2 > fs_max * fs_max) {
            // Shear break: a cohesionless frictional contact with residual friction
            bonded = false;
            bond_broken[bond] = 1;
            fl = static_cast<std::uint8_t>((fl & ~kBonded) | kBrokenBond | kJustBrokeShear);
            part[24] += 1.0;
            if (big_d < 0.0) {
              flags[k] = static_cast<std::uint8_t>(fl & ~(kTouching | kBrokenBond));
              shear[k] = Vec3::Zero();
              rest[k] = pen > 0.0 ? pen : 0.0;
              continue;
            }
          }
        }
        if (!bonded) {
          const double fs_max = fn * ((fl & kBrokenBond) ? tan_res[pair] : tan_fric[pair]);
          if (fs2 > fs_max * fs_max) fs *= fs_max / std::sqrt(fs2);  // sliding
        }
        // Force on j, reaction on i; torques (R − δ/2) n × (−F) on both (YADE JCFpm)
        const Vec3 f = fn * nrm + fs;
        const Vec3 tq = nrm.cross(fs);
        fi -= f;
        ti -= arm_i * tq;
        f_out[k] = f;
        t_out[k] = -arm_j * tq;
        fn_out[k] = fn;
        shear[k] = fs;
        flags[k] = static_cast<std::uint8_t>(fl | kTouching);
      }
      // Walls: frictionless planes, kn = 2 E R E_w R / (E R + E_w R)
      for (int q = 0; q < n_walls; ++q) {
        const ActiveWall& w = walls[q];
        const double pen = ri - w.inward * (xi[w.axis] - w.position);
        if (pen <= 0.0) continue;
        const double kw = wall_stiffness(model, i);
        const double fw = kw * pen;
        fi[w.axis] += w.inward * fw;
        double* pw = part + static_cast<std::size_t>(w.index) * 4;
        pw[0] += fw;
        pw[1] += kw;
        pw[2] += 0.5 * kw * pen * pen;
        pw[3] += 1.0;
      }
      force[i] = fi;
      torque[i] = ti;
    }
  }

  // Pass 2: forces of the pairs where p is j, external forces, gravity; health check
  const std::int32_t* by_j_offset = c.by_j_offset.data();
  const std::int32_t* by_j = c.by_j_contact.data();
  const Vec3* external = s.external_force.data();
  const double* mass = model.mass.data();
  const Vec3 g = model.settings.gravity_m_s2 / model.settings.density_scaling;  // weight from the true mass
  const bool has_gravity = !model.settings.gravity_m_s2.isZero();
  std::int64_t bad = INT64_MAX;  // lowest failing particle
#pragma omp parallel for num_threads(nt) schedule(static) reduction(min : bad)
  for (std::size_t b = 0; b < nb; ++b) {
    const std::size_t p_end = std::min(n, (b + 1) * kBlock);
    for (std::size_t p = b * kBlock; p < p_end; ++p) {
      Vec3 fp = force[p], tp = torque[p];
      for (std::int32_t q = by_j_offset[p]; q < by_j_offset[p + 1]; ++q) {
        const auto k = static_cast<std::size_t>(by_j[q]);
        if (flags[k] & kTouching) {
          fp += f_out[k];
          tp += t_out[k];
        }
      }
      fp += external[p];
      if (has_gravity) fp += mass[p] * g;
      force[p] = fp;
      torque[p] = tp;
      if (!(std::isfinite(fp.squaredNorm()) && std::isfinite(tp.squaredNorm())))
        bad = std::min(bad, static_cast<std::int64_t>(p));
    }
  }
  if (bad != INT64_MAX) {
    const auto p = static_cast<std::size_t>(bad);
    health_fail(s, "contact_forces", p,
                "non-finite force or torque (position " + std::to_string(x[p].x()) + ", " +
                    std::to_string(x[p].y()) + ", " + std::to_string(x[p].z()) + " m)");
  }

  // Wall totals, in block order
  for (Wall& w : s.walls) w.force_N = w.stiffness_N_m = w.elastic_energy_J = 0.0, w.n_contacts = 0;
  double breaks = 0.0;
  for (std::size_t b = 0; b < nb; ++b) {
    const double* part = blk + b * kStride;
    for (int q = 0; q < n_walls; ++q) {
      Wall& w = s.walls[static_cast<std::size_t>(walls[q].index)];
      const double* pw = part + static_cast<std::size_t>(walls[q].index) * 4;
      w.force_N += pw[0];
      w.stiffness_N_m += pw[1];
      w.elastic_energy_J += pw[2];
      w.n_contacts += static_cast<int>(pw[3]);
    }
    breaks += part[24];
  }

  // Crack records of the bonds broken in this step, in contact order
  if (breaks > 0.0) {
    for (std::size_t b = 0; b < nb; ++b) {
      if (blk[b * kStride + 24] == 0.0) continue;
      const std::size_t p_end = std::min(n, (b + 1) * kBlock);
      for (std::size_t i = b * kBlock; i < p_end; ++i)
        for (std::int32_t kk = offset[i]; kk < offset[i + 1]; ++kk) {
          const auto k = static_cast<std::size_t>(kk);
          const std::uint8_t fl = flags[k];
          if (!(fl & (kJustBrokeTensile | kJustBrokeShear))) continue;
          flags[k] = static_cast<std::uint8_t>(fl & ~(kJustBrokeTensile | kJustBrokeShear));
          const auto j = static_cast<std::size_t>(cj[k]);
          const Vec3 d = x[j] - x[i];
          const double dist = d.norm();
          const Vec3 nrm = d / dist;
          const double pen = radius[i] + radius[j] - dist;
          CrackRecord cr;
          cr.time_s = s.time_s;
          cr.step = s.step;
          cr.stage = s.stage;
          cr.point = x[i] + (radius[i] - 0.5 * pen) * nrm;
          cr.normal = nrm;
          cr.mode = (fl & kJustBrokeTensile) ? CrackMode::kTensile : CrackMode::kShear;
          cr.bond = cbond[k];
          cr.area_m2 = model.bond_area[static_cast<std::size_t>(cr.bond)];
          cr.material = material[i];
          cr.aggregate = model.aggregate[i];
          cr.i = static_cast<std::int32_t>(i);
          cr.j = static_cast<std::int32_t>(j);
          s.cracks.push_back(cr);
        }
    }
  }
}

}  // namespace drilos::core
