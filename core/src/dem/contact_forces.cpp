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
  // (restrict: the arrays never overlap; lets the compiler keep loads ahead of the byte
  // stores to the flags)
  const Vec3* __restrict x = s.position.data();
  const Vec3* __restrict v = s.velocity.data();
  const Vec3* __restrict omega = s.angular_velocity.data();
  Vec3* __restrict force = s.force.data();
  Vec3* __restrict torque = s.torque.data();
  const double* __restrict radius = model.radius.data();
  const std::int32_t* __restrict material = model.material.data();
  const std::int32_t* __restrict offset = c.offset.data();
  const std::int32_t* __restrict cj = c.j.data();
  const std::int32_t* __restrict cbond = c.bond.data();
  std::uint8_t* __restrict flags = c.flags.data();
  Vec3* __restrict shear = c.shear_force.data();
  double* __restrict rest = c.rest_penetration.data();
  const double* __restrict kn = c.kn.data();
  const double* __restrict ks = c.ks.data();
  double* __restrict fn_out = c.normal_force.data();
  Vec3* __restrict f_out = c.force.data();
  Vec3* __restrict t_out = c.torque_j.data();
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
      double fix = 0.0, fiy = 0.0, fiz = 0.0, tix = 0.0, tiy = 0.0, tiz = 0.0;
      const double xix = xi.x(), xiy = xi.y(), xiz = xi.z();
      const double vix = vi.x(), viy = vi.y(), viz = vi.z();
      const double wix = wi.x(), wiy = wi.y(), wiz = wi.z();
      const std::int32_t k_end = offset[i + 1];
      for (std::int32_t kk = offset[i]; kk < k_end; ++kk) {
        const auto k = static_cast<std::size_t>(kk);
        const auto j = static_cast<std::size_t>(cj[k]);
        const double* xj = x[j].data();
        const double dx = xj[0] - xix, dy = xj[1] - xiy, dz = xj[2] - xiz;
        const double dist2 = dx * dx + dy * dy + dz * dz;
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
        // Geometry: unit normal i → j, penetration δ, D = δ − δ0
        const double dist = std::sqrt(dist2);
        const double inv = 1.0 / dist;
        const double nx = dx * inv, ny = dy * inv, nz = dz * inv;
        const double pen = rsum - dist;
        const double d_rest = rest[k];
        const double big_d = pen - d_rest;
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
        if (bonded && -fn > bond_fn_max[bond]) {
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
        const double* wj = omega[j].data();
        // Shear force: the previous force carried into the new tangent plane (its normal
        // component Fs·n removed, its magnitude kept: scale 1/√(1 − ε), ε = (Fs·n)²/|Fs|², ≈ 1 + ε/2
        // for the O(θ²) values of one step), turned by the mean spin about n
        double fsx = 0.0, fsy = 0.0, fsz = 0.0;
        if (fl & kTouching) {
          fsx = shear[k].x(), fsy = shear[k].y(), fsz = shear[k].z();
          const double mag2 = fsx * fsx + fsy * fsy + fsz * fsz;
          if (mag2 > 0.0) {
            const double fs_n = fsx * nx + fsy * ny + fsz * nz;
            const double eps = fs_n * fs_n / mag2;
            const double scale = eps < 1e-6 ? 1.0 + 0.5 * eps : (eps < 1.0 ? 1.0 / std::sqrt(1.0 - eps) : 0.0);
            fsx = (fsx - fs_n * nx) * scale;
            fsy = (fsy - fs_n * ny) * scale;
            fsz = (fsz - fs_n * nz) * scale;
            const double th = 0.5 * dt * (nx * (wix + wj[0]) + ny * (wiy + wj[1]) + nz * (wiz + wj[2]));
            const double cx = ny * fsz - nz * fsy, cy = nz * fsx - nx * fsz, cz = nx * fsy - ny * fsx;
            fsx += th * cx;
            fsy += th * cy;
            fsz += th * cz;
          }
        }
        // Increment −ks vt dt, vt the tangential velocity of j relative to i at the contact
        // point: v_rel = (v_j − v_i) − (a_i ω_i + a_j ω_j) × n, arms a = R − δ/2 (the same
        // arms as the torques: energy and angular momentum are conserved)
        const double arm_i = ri - 0.5 * pen, arm_j = rj - 0.5 * pen;
        const double* vj = v[j].data();
        const double ox = arm_i * wix + arm_j * wj[0], oy = arm_i * wiy + arm_j * wj[1],
                     oz = arm_i * wiz + arm_j * wj[2];
        const double vrx = vj[0] - vix - (oy * nz - oz * ny);
        const double vry = vj[1] - viy - (oz * nx - ox * nz);
        const double vrz = vj[2] - viz - (ox * ny - oy * nx);
        const double vn = vrx * nx + vry * ny + vrz * nz;
        const double ksdt = ks[k] * dt;
        fsx -= ksdt * (vrx - vn * nx);
        fsy -= ksdt * (vry - vn * ny);
        fsz -= ksdt * (vrz - vn * nz);
        // Mohr–Coulomb: |Fs| ≤ c A + Fn tan φ (bond), Fn tan φ (frictional)
        const std::size_t pair = row + static_cast<std::size_t>(material[j]);
        const double fs2 = fsx * fsx + fsy * fsy + fsz * fsz;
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
          if (fs2 > fs_max * fs_max) {  // sliding
            const double slide = fs_max / std::sqrt(fs2);
            fsx *= slide;
            fsy *= slide;
            fsz *= slide;
          }
        }
        // Force on j, reaction on i; torques a n × (−F) on both (YADE JCFpm)
        const double fx = fn * nx + fsx, fy = fn * ny + fsy, fz = fn * nz + fsz;
        const double tqx = ny * fsz - nz * fsy, tqy = nz * fsx - nx * fsz, tqz = nx * fsy - ny * fsx;
        fix -= fx;
        fiy -= fy;
        fiz -= fz;
        tix -= arm_i * tqx;
        tiy -= arm_i * tqy;
        tiz -= arm_i * tqz;
        f_out[k] = Vec3(fx, fy, fz);
        t_out[k] = Vec3(-arm_j * tqx, -arm_j * tqy, -arm_j * tqz);
        fn_out[k] = fn;
        shear[k] = Vec3(fsx, fsy, fsz);
        flags[k] = static_cast<std::uint8_t>(fl | kTouching);
      }
      Vec3 fi(fix, fiy, fiz);
      const Vec3 ti(tix, tiy, tiz);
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
