// Stage 2 of a step: contact forces (JCFpm cohesive-frictional law, Scholtès & Donzé
// 2012; docs/physics.md §2), wall contacts, external forces and gravity, as passes over
// blocks of particles (contact_kernel.hpp); the scheduler that runs them, alone or fused
// with the integration into steps(), is step_loop.cpp.
//
// Contact pass (blocks of kBlock particles in parallel): every listed pair (i, j) of the
// block, taken in the flat contact order, is evaluated once; its force on j, torque on j
// and torque on i go into the contact. Contacts in the common states (touching without a
// break, a contact start or end; or a plain pair staying apart) go 4 at a time through an
// AVX2 path; every other contact, and the < 4 left at the end of a block, through the
// scalar law. Which path a contact takes depends only on its own state and on the block
// layout, never on the thread count, so results are identical on any number of threads.
//
// Why the law is written twice (scalar_contact and contact_chunk): the vector path covers
// only the common states and is laid out for latency (each chunk's square roots and
// divides one chunk ahead, in-lane record loads, no branches but one per chunk); the scalar
// path covers every case with early exits. One generic text would have to give up one or
// the other (the in-lane loads gave the kernel +9 %, the geometry one chunk ahead +2–3 %:
// docs/benchmarks.md). Both write the same expressions in the same order, so they give the
// same bits: ContactKernel.VectorAndScalarLawsAgreeBitForBit checks it on a scene with
// bonded, breaking, sliding and wall contacts. Change both together.
//
// Particle pass (blocks in parallel): each particle sums its row by i (reactions) and the
// pairs where it is j (transposed index), in that fixed order, adds walls, external forces
// and gravity; in steps() it is then advanced by the leapfrog at once. No atomics.
//
// Sign conventions: n = (x_j − x_i) / |x_j − x_i|; penetration δ = R_i + R_j − |x_j − x_i|;
// D = δ − δ0 (δ0 the rest penetration: the initial one for bonds, YADE's initD); the
// normal force on j is Fn n with Fn = kn D (compression > 0: j pushed away from i); the
// shear force on j is Fs. A contact that carries no force (not touching) has zero force
// and torques stored.

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "dem/contact_kernel.hpp"

#if defined(__AVX2__) && defined(__FMA__) && defined(__GNUC__)
#define DRILOS_DEM_SIMD 1
#include <immintrin.h>
#endif

namespace drilos::core {
namespace detail {
namespace {

bool g_scalar_law_only = false;

double* aligned32(std::vector<double>& buf, std::size_t n_doubles) {
  if (buf.size() < n_doubles + 4) buf.assign(n_doubles + 4, 0.0);
  const auto addr = reinterpret_cast<std::uintptr_t>(buf.data());
  return buf.data() + ((32 - addr % 32) % 32) / sizeof(double);
}

}  // namespace

void use_scalar_contact_law_only(bool on) { g_scalar_law_only = on; }

Kernel make_kernel(const Model& model, State& s) {
  Kernel K{};
  Contacts& c = s.contacts;
  K.model = &model;
  K.n = model.n_particles;
  K.nb = n_blocks(K.n);
  K.nm = model.materials.size();
  K.dt = s.dt_s;
  K.rebond = model.settings.rebond;
  K.lambda_u = model.settings.unloading_stiffness_ratio;
  K.plastic = K.lambda_u > 1.0;
  K.keep_plastic = 1.0 - 1.0 / K.lambda_u;
  K.scalar_only = g_scalar_law_only;
  double* pk = aligned32(s.scratch_pack, 12 * K.n);
  K.pk_x = pk;
  K.pk_v = pk + 4 * K.n;
  K.pk_w = pk + 8 * K.n;
  K.x = s.position.data();
  K.v = s.velocity.data();
  K.omega = s.angular_velocity.data();
  K.force = s.force.data();
  K.torque = s.torque.data();
  K.x_ref = s.reference_position.data();
  K.external = s.external_force.data();
  K.radius = model.radius.data();
  K.mass = model.weight_mass.data();
  K.inv_mass = model.inv_mass.data();
  K.inv_inertia = model.inv_inertia.data();
  K.material = model.material.data();
  K.offset = c.offset.data();
  K.ci = c.i.data();
  K.cj = c.j.data();
  K.cbond = c.bond.data();
  K.by_j_offset = c.by_j_offset.data();
  K.by_j = c.by_j_contact.data();
  K.flags = c.flags.data();
  K.shear = c.shear_force.data();
  K.rest = c.rest_penetration.data();
  if (c.plastic_penetration.size() != c.size()) c.plastic_penetration.assign(c.size(), 0.0);
  K.plastic_pen = c.plastic_penetration.data();
  K.kn = c.kn.data();
  K.ks = c.ks.data();
  if (c.torque_i.size() != c.size()) c.torque_i.assign(c.size(), Vec3::Zero());
  K.fn_out = c.normal_force.data();
  K.f_out = c.force.data();
  K.tj_out = c.torque_j.data();
  K.ti_out = c.torque_i.data();
  K.tan_fric = model.pair_tan_friction.data();
  K.tan_res = model.pair_tan_residual.data();
  K.bond_fn_max = model.bond_tensile_force.data();
  K.bond_fs_coh = model.bond_cohesion_force.data();
  K.bond_broken = s.bond_broken.data();
  K.bond_rest = s.bond_rest_penetration.data();
  K.wall_state = s.walls.data();
  K.n_walls = 0;
  for (int w = 0; w < 6; ++w)
    if (s.walls[static_cast<std::size_t>(w)].mode != WallMode::kOff)
      K.walls[K.n_walls++] = {w, wall_axis(w), wall_inward(w)};
  K.g = model.settings.gravity_m_s2;  // weight from the true mass (weight_mass)
  K.has_gravity = !model.settings.gravity_m_s2.isZero();
  K.lf = Leapfrog{K.dt, 0.5 * K.dt, model.settings.local_damping};
  K.max_ratio2 = model.settings.max_step_displacement_ratio * model.settings.max_step_displacement_ratio;
  K.skin = model.verlet_skin;
  if (s.scratch_block.size() < K.nb * kStride) s.scratch_block.assign(K.nb * kStride, 0.0);
  K.blk = s.scratch_block.data();
  return K;
}

// Copies the particles of block b into the packed arrays.
void pack_block(const Kernel& K, std::size_t b) {
  for (std::size_t p = b * kBlock; p < block_end(K, b); ++p) {
    double* px = K.pk_x + 4 * p;
    double* pv = K.pk_v + 4 * p;
    double* pw = K.pk_w + 4 * p;
    for (int a = 0; a < 3; ++a) px[a] = K.x[p][a], pv[a] = K.v[p][a], pw[a] = K.omega[p][a];
    px[3] = K.radius[p];
    pv[3] = pw[3] = 0.0;
  }
}


namespace {

// Contact k carries no force: zero outputs.
// Wall contacts of particle p: frictionless planes, kn = 2 E R E_w R / (E R + E_w R). Adds the
// wall forces to f[axis] and the per-wall sums (force, stiffness, energy, count) to the
// block partials.
inline void add_wall_forces(const Kernel& K, std::size_t p, double* part, double* f) {
  const double r = K.radius[p];
  for (int q = 0; q < K.n_walls; ++q) {
    const ActiveWall& w = K.walls[q];
    const double pen = r - w.inward * (K.x[p][w.axis] - K.wall_state[w.index].position_m);
    if (pen <= 0.0) continue;
    const double kw = wall_stiffness(*K.model, p);
    const double fw = kw * pen;
    f[w.axis] += w.inward * fw;
    double* pw = part + static_cast<std::size_t>(w.index) * 4;
    pw[0] += fw;
    pw[1] += kw;
    pw[2] += 0.5 * kw * pen * pen;
    pw[3] += 1.0;
  }
}

inline void zero_outputs(const Kernel& K, std::size_t k) {
  K.f_out[k] = Vec3::Zero();
  K.tj_out[k] = Vec3::Zero();
  K.ti_out[k] = Vec3::Zero();
  K.fn_out[k] = 0.0;
}

// The JCFpm law for contact k, every case (breaks, contact start and end, sliding,
// re-bonding). part[kSlotBreaks] counts the breaks.
void scalar_contact(const Kernel& K, std::size_t k, double* part) {
  const auto i = static_cast<std::size_t>(K.ci[k]);
  const auto j = static_cast<std::size_t>(K.cj[k]);
  const double* xi = K.pk_x + 4 * i;
  const double* xj = K.pk_x + 4 * j;
  const double dx = xj[0] - xi[0], dy = xj[1] - xi[1], dz = xj[2] - xi[2];
  const double dist2 = dx * dx + dy * dy + dz * dz;
  const double ri = xi[3], rj = xj[3];
  const double rsum = ri + rj;
  std::uint8_t fl = K.flags[k];
  // Plain pair apart: no contact (a contact that just ended forgets its history)
  if (!(fl & (kBonded | kBrokenBond)) && dist2 >= rsum * rsum) {
    if (fl & kTouching) {
      K.flags[k] = static_cast<std::uint8_t>(fl & ~kTouching);
      K.shear[k] = Vec3::Zero();
      K.rest[k] = 0.0;
      K.plastic_pen[k] = 0.0;
    }
    zero_outputs(K, k);
    return;
  }
  // Geometry: unit normal i → j, penetration δ, D = δ − δ0
  const double dist = std::sqrt(dist2);
  const double inv = 1.0 / dist;
  const double nx = dx * inv, ny = dy * inv, nz = dz * inv;
  const double pen = rsum - dist;
  const double d_rest = K.rest[k];
  const double big_d = pen - d_rest;
  const std::int32_t bond = K.cbond[k];
  // Re-bonding (optional): a broken bond whose spheres touch again, same strength
  if (K.rebond && !(fl & (kBonded | kBrokenBond)) && bond >= 0 && big_d > 0.0) {
    fl = static_cast<std::uint8_t>(kBonded | (fl & kTouching));
    K.bond_broken[bond] = 0;
    K.bond_rest[bond] = d_rest;
  }
  bool bonded = fl & kBonded;
  double fn = K.kn[k] * big_d;  // Fn = kn D, compression > 0
  // Tensile break: −Fn > Fn,max = σt A (JCFpm)
  if (bonded && -fn > K.bond_fn_max[bond]) {
    bonded = false;
    K.bond_broken[bond] = 1;
    fl = static_cast<std::uint8_t>((fl & ~kBonded) | kJustBrokeTensile);
    part[kSlotBreaks] += 1.0;
  }
  // Not bonded and D < 0: no contact; the rest state relaxes to the current overlap
  // (≥ 0) so that a later contact starts without a force jump
  if (!bonded && big_d < 0.0) {
    K.flags[k] = static_cast<std::uint8_t>(fl & ~(kTouching | kBrokenBond));
    K.shear[k] = Vec3::Zero();
    K.rest[k] = pen > 0.0 ? pen : 0.0;
    K.plastic_pen[k] = 0.0;
    zero_outputs(K, k);
    return;
  }
  const double* wi = K.pk_w + 4 * i;
  const double* wj = K.pk_w + 4 * j;
  // Shear force: the previous force carried into the new tangent plane (its normal
  // component Fs·n removed, its magnitude kept: scale 1/√(1 − ε), ε = (Fs·n)²/|Fs|², ≈ 1 + ε/2
  // for the O(θ²) values of one step), turned by the mean spin about n
  double fsx = 0.0, fsy = 0.0, fsz = 0.0;
  if (fl & kTouching) {
    fsx = K.shear[k].x(), fsy = K.shear[k].y(), fsz = K.shear[k].z();
    const double mag2 = fsx * fsx + fsy * fsy + fsz * fsz;
    if (mag2 > 0.0) {
      const double fs_n = fsx * nx + fsy * ny + fsz * nz;
      const double eps = fs_n * fs_n / mag2;
      const double scale = eps < 1e-6 ? 1.0 + 0.5 * eps : (eps < 1.0 ? 1.0 / std::sqrt(1.0 - eps) : 0.0);
      fsx = (fsx - fs_n * nx) * scale;
      fsy = (fsy - fs_n * ny) * scale;
      fsz = (fsz - fs_n * nz) * scale;
      const double th = 0.5 * K.dt * (nx * (wi[0] + wj[0]) + ny * (wi[1] + wj[1]) + nz * (wi[2] + wj[2]));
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
  const double* vi = K.pk_v + 4 * i;
  const double* vj = K.pk_v + 4 * j;
  const double ox = arm_i * wi[0] + arm_j * wj[0], oy = arm_i * wi[1] + arm_j * wj[1],
               oz = arm_i * wi[2] + arm_j * wj[2];
  const double vrx = vj[0] - vi[0] - (oy * nz - oz * ny);
  const double vry = vj[1] - vi[1] - (oz * nx - ox * nz);
  const double vrz = vj[2] - vi[2] - (ox * ny - oy * nx);
  const double vn = vrx * nx + vry * ny + vrz * nz;
  const double ksdt = K.ks[k] * K.dt;
  fsx -= ksdt * (vrx - vn * nx);
  fsy -= ksdt * (vry - vn * ny);
  fsz -= ksdt * (vrz - vn * nz);
  // Mohr–Coulomb: |Fs| ≤ c A + Fn tan φ (bond), Fn tan φ (frictional)
  const std::size_t pair = static_cast<std::size_t>(K.material[i]) * K.nm + static_cast<std::size_t>(K.material[j]);
  const double fs2 = fsx * fsx + fsy * fsy + fsz * fsz;
  if (bonded) {
    const double fs_max = K.bond_fs_coh[bond] + fn * K.tan_fric[pair];
    if (fs_max < 0.0 || fs2 > fs_max * fs_max) {
      // Shear break: a cohesionless frictional contact with residual friction
      bonded = false;
      K.bond_broken[bond] = 1;
      fl = static_cast<std::uint8_t>((fl & ~kBonded) | kBrokenBond | kJustBrokeShear);
      part[kSlotBreaks] += 1.0;
      if (big_d < 0.0) {
        K.flags[k] = static_cast<std::uint8_t>(fl & ~(kTouching | kBrokenBond));
        K.shear[k] = Vec3::Zero();
        K.rest[k] = pen > 0.0 ? pen : 0.0;
        K.plastic_pen[k] = 0.0;
        zero_outputs(K, k);
        return;
      }
    }
  }
  if (!bonded && K.plastic) {
    // Walton–Braun: on the loading line kn D the plastic penetration follows Dmax (1 − 1/λ);
    // below it the contact unloads along λ kn (D − Dp), never in tension
    const double fn_unload = K.lambda_u * K.kn[k] * (big_d - K.plastic_pen[k]);
    if (fn_unload >= fn)
      K.plastic_pen[k] = big_d * K.keep_plastic;
    else
      fn = fn_unload > 0.0 ? fn_unload : 0.0;
  }
  if (!bonded) {
    const double fs_max = fn * ((fl & kBrokenBond) ? K.tan_res[pair] : K.tan_fric[pair]);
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
  K.f_out[k] = Vec3(fx, fy, fz);
  K.tj_out[k] = Vec3(-arm_j * tqx, -arm_j * tqy, -arm_j * tqz);
  K.ti_out[k] = Vec3(-arm_i * tqx, -arm_i * tqy, -arm_i * tqz);
  K.fn_out[k] = fn;
  K.shear[k] = Vec3(fsx, fsy, fsz);
  K.flags[k] = static_cast<std::uint8_t>(fl | kTouching);
}

#ifdef DRILOS_DEM_SIMD
// ---- AVX2 path: 4 contacts per call, GCC vector arithmetic on __m256d -------------------
using D4 = __m256d;
using M4 = decltype(D4{} < D4{});  // lane masks (all bits set / clear)

inline D4 bc(double a) { return _mm256_set1_pd(a); }
inline D4 vsqrt(D4 a) { return _mm256_sqrt_pd(a); }

// Components of the packed records (4 doubles, aligned) of particles idx[0..3]: the low and
// high halves of records 0|2 and 1|3 are loaded into one register each (an insert from
// memory, no cross-lane shuffle), then unpacked within the 128-bit lanes.
inline void load_records(const double* base, const std::int32_t* idx, D4& a, D4& b, D4& c, D4& d) {
  const double* r0 = base + 4 * static_cast<std::size_t>(idx[0]);
  const double* r1 = base + 4 * static_cast<std::size_t>(idx[1]);
  const double* r2 = base + 4 * static_cast<std::size_t>(idx[2]);
  const double* r3 = base + 4 * static_cast<std::size_t>(idx[3]);
  const D4 lo02 = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_load_pd(r0)), _mm_load_pd(r2), 1);  // x0 y0 x2 y2
  const D4 lo13 = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_load_pd(r1)), _mm_load_pd(r3), 1);  // x1 y1 x3 y3
  const D4 hi02 = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_load_pd(r0 + 2)), _mm_load_pd(r2 + 2), 1);
  const D4 hi13 = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_load_pd(r1 + 2)), _mm_load_pd(r3 + 2), 1);
  a = _mm256_unpacklo_pd(lo02, lo13);  // x0 x1 x2 x3
  b = _mm256_unpackhi_pd(lo02, lo13);
  c = _mm256_unpacklo_pd(hi02, hi13);
  d = _mm256_unpackhi_pd(hi02, hi13);
}

// Components of 4 consecutive Vec3 (12 doubles, no read outside them): 128-bit halves
// inserted into (x0 y0 | x2 y2), (x1 y1 | x3 y3), (z0 x1 | z2 x3), (y1 z1 | y3 z3), then
// unpacked and blended within the 128-bit lanes.
inline void load_vec3x4(const Vec3* p, D4& x, D4& y, D4& z) {
  const double* s = p->data();
  const D4 a = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(s)), _mm_loadu_pd(s + 6), 1);
  const D4 b = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(s + 3)), _mm_loadu_pd(s + 9), 1);
  const D4 c = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(s + 2)), _mm_loadu_pd(s + 8), 1);
  const D4 d = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(s + 4)), _mm_loadu_pd(s + 10), 1);
  x = _mm256_unpacklo_pd(a, b);
  y = _mm256_unpackhi_pd(a, b);
  z = _mm256_blend_pd(c, d, 0xA);
}

// Stores 4 consecutive Vec3 from their components (12 doubles, no write outside them).
inline void store_vec3x4(Vec3* p, D4 x, D4 y, D4 z) {
  double* s = p->data();
  const D4 a = _mm256_unpacklo_pd(x, y);  // x0 y0 | x2 y2
  const D4 c = _mm256_blend_pd(z, x, 0xA);  // z0 x1 | z2 x3
  const D4 d = _mm256_unpackhi_pd(y, z);  // y1 z1 | y3 z3
  _mm256_storeu_pd(s, _mm256_permute2f128_pd(a, c, 0x20));      // x0 y0 z0 x1
  _mm256_storeu_pd(s + 4, _mm256_permute2f128_pd(d, a, 0x30));  // y1 z1 x2 y2
  _mm256_storeu_pd(s + 8, _mm256_permute2f128_pd(c, d, 0x31));  // z2 x3 y3 z3
}

// The first part of a chunk, which only reads the positions and the contacts' own history:
// unit normals, penetrations and the tilt of the shear history out of the new tangent
// plane. contact_block() computes it one chunk ahead, so that its square roots and divides
// (the longest latencies of the law) run while the previous chunk finishes.
struct ChunkGeometry {
  D4 ri, rj, dist2, rsum, nx, ny, nz, pen;
  D4 sx0, sy0, sz0, fs_n, eps;
};

__attribute__((always_inline)) inline ChunkGeometry chunk_geometry(const Kernel& K, std::size_t k0) {
  const D4 zero = bc(0.0), one = bc(1.0);
  ChunkGeometry g;
  D4 xi, yi, zi, xj, yj, zj;
  load_records(K.pk_x, K.ci + k0, xi, yi, zi, g.ri);
  load_records(K.pk_x, K.cj + k0, xj, yj, zj, g.rj);
  const D4 dx = xj - xi, dy = yj - yi, dz = zj - zi;
  g.dist2 = dx * dx + dy * dy + dz * dz;
  g.rsum = g.ri + g.rj;
  const D4 dist = vsqrt(g.dist2);
  const D4 inv = one / dist;
  g.nx = dx * inv, g.ny = dy * inv, g.nz = dz * inv;
  g.pen = g.rsum - dist;
  load_vec3x4(K.shear + k0, g.sx0, g.sy0, g.sz0);
  const D4 mag2 = g.sx0 * g.sx0 + g.sy0 * g.sy0 + g.sz0 * g.sz0;
  g.fs_n = g.sx0 * g.nx + g.sy0 * g.ny + g.sz0 * g.nz;
  g.eps = mag2 > zero ? g.fs_n * g.fs_n / mag2 : zero;  // |Fs| = 0: nothing to turn
  return g;
}

// Contacts k0..k0+3 (same law as scalar_contact) in the common states: touching (bonded,
// or frictional, sliding and the plastic law included) without a break or an end, or a
// plain pair that stays apart. The other lanes are then redone by scalar_contact from their
// unchanged history.
__attribute__((always_inline)) inline void contact_chunk(const Kernel& K, std::size_t k0, const ChunkGeometry& g,
                                                        double* part) {
  const std::int32_t* ii = K.ci + k0;
  const std::int32_t* jj = K.cj + k0;
  const D4 zero = bc(0.0), one = bc(1.0), half = bc(0.5);
  // State of the 4 contacts
  const std::uint8_t* fb = K.flags + k0;
  const std::int32_t* bd = K.cbond + k0;
  std::int32_t fl4;
  std::memcpy(&fl4, fb, sizeof fl4);
  const M4 fl = std::bit_cast<M4>(_mm256_cvtepu8_epi64(_mm_cvtsi32_si128(fl4)));
  const M4 none{};  // all clear
  const M4 touching = (fl & static_cast<long>(kTouching)) != none;
  const M4 bonded = (fl & static_cast<long>(kBonded)) != none;
  const M4 broken = (fl & static_cast<long>(kBrokenBond)) != none;
  // Geometry (unit normal i → j, penetration δ), D = δ − δ0, Fn = kn D
  const D4 ri = g.ri, rj = g.rj, dist2 = g.dist2, rsum = g.rsum, nx = g.nx, ny = g.ny, nz = g.nz, pen = g.pen;
  D4 pad;
  const D4 big_d = pen - _mm256_loadu_pd(K.rest + k0);
  const D4 fn = _mm256_loadu_pd(K.kn + k0) * big_d;
  // A plain pair apart that was apart: no force, nothing changes
  const M4 idle = ~touching & ~bonded & ~broken & (dist2 >= rsum * rsum);
  // Left to the scalar law (first part): contact start, end without a bond, tensile break,
  // re-bonding
  const __m128i bidx = _mm_loadu_si128(reinterpret_cast<const __m128i*>(bd));
  const D4 bmask = std::bit_cast<D4>(bonded);
  const D4 fn_max = _mm256_mask_i32gather_pd(zero, K.bond_fn_max, bidx, bmask, 8);
  M4 rare = ~touching | (~bonded & ((big_d < zero) | (~broken & (dist2 >= rsum * rsum)))) | (bonded & (-fn > fn_max));
  if (K.rebond) {
    const M4 bond = {bd[0], bd[1], bd[2], bd[3]};
    rare |= ~bonded & ~broken & (bond >= none) & (big_d > zero);
  }
  // Shear history carried into the new tangent plane, magnitude kept, turned by the mean spin
  D4 wxi, wyi, wzi, wxj, wyj, wzj;
  load_records(K.pk_w, ii, wxi, wyi, wzi, pad);
  load_records(K.pk_w, jj, wxj, wyj, wzj, pad);
  const D4 sx0 = g.sx0, sy0 = g.sy0, sz0 = g.sz0, fs_n = g.fs_n, eps = g.eps;
  const M4 small = eps < bc(1e-6);
  const D4 scale = _mm256_movemask_pd(std::bit_cast<D4>(small)) == 0xF
                       ? one + half * eps  // (the usual case: no square root on the critical path)
                       : (small ? one + half * eps : (eps < one ? one / vsqrt(one - eps) : zero));
  D4 fsx = (sx0 - fs_n * nx) * scale, fsy = (sy0 - fs_n * ny) * scale, fsz = (sz0 - fs_n * nz) * scale;
  const D4 th = bc(0.5 * K.dt) * (nx * (wxi + wxj) + ny * (wyi + wyj) + nz * (wzi + wzj));
  const D4 cx = ny * fsz - nz * fsy, cy = nz * fsx - nx * fsz, cz = nx * fsy - ny * fsx;
  fsx += th * cx;
  fsy += th * cy;
  fsz += th * cz;
  // Increment −ks vt dt (relative velocity at the contact point, arms R − δ/2)
  const D4 arm_i = ri - half * pen, arm_j = rj - half * pen;
  {
    D4 vxi, vyi, vzi, vxj, vyj, vzj;
    load_records(K.pk_v, ii, vxi, vyi, vzi, pad);
    load_records(K.pk_v, jj, vxj, vyj, vzj, pad);
    const D4 ox = arm_i * wxi + arm_j * wxj, oy = arm_i * wyi + arm_j * wyj, oz = arm_i * wzi + arm_j * wzj;
    const D4 vrx = vxj - vxi - (oy * nz - oz * ny);
    const D4 vry = vyj - vyi - (oz * nx - ox * nz);
    const D4 vrz = vzj - vzi - (ox * ny - oy * nx);
    const D4 vn = vrx * nx + vry * ny + vrz * nz;
    const D4 ksdt = _mm256_loadu_pd(K.ks + k0) * bc(K.dt);
    fsx -= ksdt * (vrx - vn * nx);
    fsy -= ksdt * (vry - vn * ny);
    fsz -= ksdt * (vrz - vn * nz);
  }
  const D4 fs2 = fsx * fsx + fsy * fsy + fsz * fsz;
  // Mohr–Coulomb: a bond breaks beyond c A + Fn tan φ (scalar law); a frictional contact slides
  D4 tan_f, tan_r;
  if (K.nm == 1) {
    tan_f = bc(K.tan_fric[0]);
    tan_r = bc(K.tan_res[0]);
  } else {
    alignas(32) double tf[4], tr[4];
    for (int l = 0; l < 4; ++l) {
      const std::size_t pair = static_cast<std::size_t>(K.material[ii[l]]) * K.nm +
                               static_cast<std::size_t>(K.material[jj[l]]);
      tf[l] = K.tan_fric[pair];
      tr[l] = K.tan_res[pair];
    }
    tan_f = _mm256_load_pd(tf);
    tan_r = _mm256_load_pd(tr);
  }
  const D4 fs_coh = _mm256_mask_i32gather_pd(zero, K.bond_fs_coh, bidx, bmask, 8);
  const D4 fs_max_b = fs_coh + fn * tan_f;
  rare |= bonded & ((fs_max_b < zero) | (fs2 > fs_max_b * fs_max_b));
  rare &= ~idle;
  // Plastic unbonded contacts (Walton–Braun, as in scalar_contact): the unloading line
  // λ kn (D − Dp) below the loading line kn D; Dp follows D (1 − 1/λ) on the loading line
  D4 fn_u = fn;  // the normal force of the unbonded lanes
  if (K.plastic) {
    const D4 dp = _mm256_loadu_pd(K.plastic_pen + k0);
    const D4 fn_unload = bc(K.lambda_u) * _mm256_loadu_pd(K.kn + k0) * (big_d - dp);
    const M4 loading = fn_unload >= fn;
    fn_u = loading ? fn : (fn_unload > zero ? fn_unload : zero);
    const M4 update = loading & ~bonded & ~rare & ~idle;
    _mm256_storeu_pd(K.plastic_pen + k0, update ? big_d * bc(K.keep_plastic) : dp);
  }
  const D4 fs_max_u = fn_u * (broken ? tan_r : tan_f);
  const M4 sliding = ~bonded & ~idle & (fs2 > fs_max_u * fs_max_u);
  if (_mm256_movemask_pd(std::bit_cast<D4>(sliding)) != 0) {
    const D4 slide = sliding ? fs_max_u / vsqrt(fs2) : one;
    fsx *= slide;
    fsy *= slide;
    fsz *= slide;
  }
  // Force on j, torques a n × (−F) on j and on i; an idle lane carries no force (its
  // history is zero and stays zero)
  const D4 fn_o = idle ? zero : (bonded ? fn : fn_u);
  fsx = idle ? zero : fsx, fsy = idle ? zero : fsy, fsz = idle ? zero : fsz;
  const D4 tqx = ny * fsz - nz * fsy, tqy = nz * fsx - nx * fsz, tqz = nx * fsy - ny * fsx;
  store_vec3x4(K.f_out + k0, fn_o * nx + fsx, fn_o * ny + fsy, fn_o * nz + fsz);
  store_vec3x4(K.tj_out + k0, -(arm_j * tqx), -(arm_j * tqy), -(arm_j * tqz));
  store_vec3x4(K.ti_out + k0, -(arm_i * tqx), -(arm_i * tqy), -(arm_i * tqz));
  _mm256_storeu_pd(K.fn_out + k0, fn_o);
  // The history of the common lanes; flags and rest state do not change
  store_vec3x4(K.shear + k0, rare ? sx0 : fsx, rare ? sy0 : fsy, rare ? sz0 : fsz);
  unsigned bits = static_cast<unsigned>(_mm256_movemask_pd(std::bit_cast<D4>(rare)));
  while (bits != 0) {
    scalar_contact(K, k0 + static_cast<std::size_t>(std::countr_zero(bits)), part);
    bits &= bits - 1;
  }
}

// (x, y, z, 0) of a Vec3, and back
inline D4 load3(const Vec3& a) { return _mm256_maskload_pd(a.data(), _mm256_setr_epi64x(-1, -1, -1, 0)); }
inline void store3(Vec3& a, D4 v) {
  _mm_storeu_pd(a.data(), _mm256_castpd256_pd128(v));
  _mm_store_sd(a.data() + 2, _mm256_extractf128_pd(v, 1));
}
// (|a|², |b|², |c|², 0) over x, y, z, each summed (x² + y²) + z²: a 4×4 transpose of the
// squares in registers (no round trip through memory).
inline D4 norms2_3(D4 a, D4 b, D4 c) {
  a *= a, b *= b, c *= c;
  const D4 t0 = _mm256_unpacklo_pd(a, b), t1 = _mm256_unpackhi_pd(a, b);  // (ax bx | az bz), (ay by | ·)
  const D4 t2 = _mm256_unpacklo_pd(c, bc(0.0)), t3 = _mm256_unpackhi_pd(c, bc(0.0));
  const D4 x = _mm256_permute2f128_pd(t0, t2, 0x20), y = _mm256_permute2f128_pd(t1, t3, 0x20);
  const D4 z = _mm256_permute2f128_pd(t0, t2, 0x31);
  return (x + y) + z;
}
// Lanes where the sphere (centre xr, radius r) reaches within 1e-9 r of the lower or upper
// wall of that axis (a superset of the wall contacts that add_wall_forces finds).
inline M4 near_wall(D4 xr, double r, D4 wall_lo, D4 wall_hi) {
  const D4 reach = bc(r * (1.0 + 1e-9));
  return ((xr - reach) < wall_lo) | ((xr + reach) > wall_hi);
}
// Cundall damping of an acceleration (a_k ← a_k (1 − λ sign(a_k (v_k + a_k dt/2))))
inline D4 damp4(D4 a, D4 v, D4 lambda, D4 half_dt) {
  const D4 zero = bc(0.0);
  const D4 q = a * (v + half_dt * a);
  const D4 dl = q > zero ? lambda : (q < zero ? -lambda : zero);
  return a * (bc(1.0) - dl);
}

// particle_block() with `advance`, 4 lanes per vector (x, y, z, 0).
void particle_block_simd(const Kernel& K, std::size_t b, double* part) {
  // (pointers in registers: the stores below cannot move them)
  const Vec3* __restrict f_out = K.f_out;
  const Vec3* __restrict ti_out = K.ti_out;
  const Vec3* __restrict tj_out = K.tj_out;
  const std::int32_t* __restrict offset = K.offset;
  const std::int32_t* __restrict by_j_offset = K.by_j_offset;
  const std::int32_t* __restrict by_j = K.by_j;
  const Vec3* __restrict external = K.external;
  const Vec3* __restrict x_ref = K.x_ref;
  const double* __restrict radius = K.radius;
  const double* __restrict inv_mass = K.inv_mass;
  const double* __restrict inv_inertia = K.inv_inertia;
  const double* __restrict mass = K.mass;
  Vec3* __restrict force = K.force;
  Vec3* __restrict torque = K.torque;
  double* __restrict pk_x = K.pk_x;
  double* __restrict pk_v = K.pk_v;
  double* __restrict pk_w = K.pk_w;
  Vec3* __restrict x = K.x;
  Vec3* __restrict v = K.v;
  Vec3* __restrict omega = K.omega;
  const double max_ratio2 = K.max_ratio2;
  const bool has_gravity = K.has_gravity;
  const int n_walls = K.n_walls;
  std::fill(part, part + 24, 0.0);
  LargestTwo moved;
  double bad_force = -1.0, bad_motion = -1.0;
  const D4 zero = bc(0.0), dt = bc(K.lf.dt), half_dt = bc(K.lf.half_dt), lambda = bc(K.lf.lambda);
  const D4 inf = bc(std::numeric_limits<double>::infinity());
  const bool damped = K.lf.lambda > 0.0;
  const D4 g = load3(K.g);
  // Wall prefilter: a particle whose sphere is clear of every active wall (by a margin far
  // above rounding) skips the exact wall test. Lanes x, y, z: lower walls' positions (−inf
  // when off), upper walls' (+inf); lane 3 never touches.
  alignas(32) double wlo[4], whi[4];
  for (int a = 0; a < 4; ++a) {
    wlo[a] = -std::numeric_limits<double>::infinity();
    whi[a] = std::numeric_limits<double>::infinity();
  }
  for (int q = 0; q < n_walls; ++q) {
    const ActiveWall& w = K.walls[q];
    (w.inward > 0.0 ? wlo : whi)[w.axis] = K.wall_state[w.index].position_m;
  }
  const D4 wall_lo = _mm256_load_pd(wlo), wall_hi = _mm256_load_pd(whi);
  for (std::size_t p = b * kBlock; p < block_end(K, b); ++p) {
    D4 fp = zero, tp = zero;
    for (std::int32_t kk = offset[p]; kk < offset[p + 1]; ++kk) {
      const auto k = static_cast<std::size_t>(kk);
      fp -= load3(f_out[k]);
      tp += load3(ti_out[k]);
    }
    const double r = radius[p];
    if (n_walls > 0 && _mm256_movemask_pd(std::bit_cast<D4>(near_wall(_mm256_load_pd(pk_x + 4 * p), r, wall_lo, wall_hi))) != 0) {
      alignas(32) double fw4[4] = {0.0, 0.0, 0.0, 0.0};
      add_wall_forces(K, p, part, fw4);
      fp += _mm256_load_pd(fw4);
    }
    for (std::int32_t q = by_j_offset[p]; q < by_j_offset[p + 1]; ++q) {
      const auto k = static_cast<std::size_t>(by_j[q]);
      fp += load3(f_out[k]);
      tp += load3(tj_out[k]);
    }
    fp += load3(external[p]);
    if (has_gravity) fp += bc(mass[p]) * g;
    store3(force[p], fp);
    store3(torque[p], tp);
    // Finite resultants: |F|², |T|² below infinity (false for NaN)
    if (_mm256_movemask_pd(std::bit_cast<D4>(norms2_3(fp, tp, zero) < inf)) != 0xF) {
      if (bad_force < 0.0) bad_force = static_cast<double>(p);
      continue;
    }
    // Leapfrog (the packed records: lane 3 of x holds R and stays, as a, v, ω are 0 there)
    double* px = pk_x + 4 * p;
    double* pv = pk_v + 4 * p;
    double* pw = pk_w + 4 * p;
    const D4 v0 = _mm256_load_pd(pv), w0 = _mm256_load_pd(pw);
    D4 a = fp * bc(inv_mass[p]);
    D4 alpha = tp * bc(inv_inertia[p]);
    if (damped) {
      a = damp4(a, v0, lambda, half_dt);
      alpha = damp4(alpha, w0, lambda, half_dt);
    }
    const D4 v1 = v0 + dt * a, w1 = w0 + dt * alpha;
    const D4 dx = dt * v1;
    const D4 x1 = _mm256_load_pd(px) + dx;
    _mm256_store_pd(px, x1);
    _mm256_store_pd(pv, v1);
    _mm256_store_pd(pw, w1);
    store3(x[p], x1);
    store3(v[p], v1);
    store3(omega[p], w1);
    // Health: finite, and no jump of more than a fraction of the radius in one step
    // (lanes |dx|², |ω|² against their bounds); the displacement since the rebuild (lane 2)
    const D4 lim = _mm256_setr_pd(max_ratio2 * r * r, std::numeric_limits<double>::infinity(), 0.0, 0.0);
    const D4 nm = norms2_3(dx, w1, x1 - load3(x_ref[p]));
    const int within = _mm256_movemask_pd(std::bit_cast<D4>(nm <= lim)) & _mm256_movemask_pd(std::bit_cast<D4>(nm < inf));
    if ((within & 3) != 3 && bad_motion < 0.0) bad_motion = static_cast<double>(p);
    moved.add(_mm_cvtsd_f64(_mm256_extractf128_pd(nm, 1)));
  }
  part[kSlotMoved] = moved.d1;
  part[kSlotMoved2] = moved.d2;
  part[kSlotBadForce] = bad_force;
  part[kSlotBadMotion] = bad_motion;
}
#endif

}  // namespace

// The contacts of the particles of block b, in contact order (the geometry of each chunk of
// 4 computed while the chunk before it is evaluated).
void contact_block(const Kernel& K, std::size_t b, double* part) {
  part[kSlotBreaks] = 0.0;
  std::size_t k = static_cast<std::size_t>(K.offset[b * kBlock]);
  const auto k_end = static_cast<std::size_t>(K.offset[block_end(K, b)]);
#ifdef DRILOS_DEM_SIMD
  if (!K.scalar_only && k + 4 <= k_end) {
    ChunkGeometry g = chunk_geometry(K, k);
    for (; k + 8 <= k_end; k += 4) {
      const ChunkGeometry next = chunk_geometry(K, k + 4);
      contact_chunk(K, k, g, part);
      g = next;
    }
    contact_chunk(K, k, g, part);
    k += 4;
  }
#endif
  for (; k < k_end; ++k) scalar_contact(K, k, part);
}

// Resultants of the particles of block b: reactions of their pairs by i, walls, pairs by j,
// external forces, gravity; health check; with `advance`, the leapfrog step, the packed
// copy and the neighbour-list displacement test.
void particle_block(const Kernel& K, std::size_t b, double* part, bool advance) {
  std::fill(part, part + 24, 0.0);
  LargestTwo moved;
  double bad_force = -1.0, bad_motion = -1.0;
  for (std::size_t p = b * kBlock; p < block_end(K, b); ++p) {
    Vec3 fp = Vec3::Zero(), tp = Vec3::Zero();
    for (std::int32_t kk = K.offset[p]; kk < K.offset[p + 1]; ++kk) {
      const auto k = static_cast<std::size_t>(kk);
      fp -= K.f_out[k];
      tp += K.ti_out[k];
    }
    const double r = K.radius[p];
    add_wall_forces(K, p, part, fp.data());
    for (std::int32_t q = K.by_j_offset[p]; q < K.by_j_offset[p + 1]; ++q) {
      const auto k = static_cast<std::size_t>(K.by_j[q]);
      fp += K.f_out[k];
      tp += K.tj_out[k];
    }
    fp += K.external[p];
    if (K.has_gravity) fp += K.mass[p] * K.g;
    K.force[p] = fp;
    K.torque[p] = tp;
    if (!(std::isfinite(fp.squaredNorm()) && std::isfinite(tp.squaredNorm()))) {
      if (bad_force < 0.0) bad_force = static_cast<double>(p);
      continue;
    }
    if (!advance) continue;
    if (!leapfrog_particle(K.lf, fp, tp, K.inv_mass[p], K.inv_inertia[p], K.max_ratio2 * r * r, K.x[p], K.v[p],
                           K.omega[p]) &&
        bad_motion < 0.0)
      bad_motion = static_cast<double>(p);
    double* px = K.pk_x + 4 * p;
    double* pv = K.pk_v + 4 * p;
    double* pw = K.pk_w + 4 * p;
    for (int a = 0; a < 3; ++a) px[a] = K.x[p][a], pv[a] = K.v[p][a], pw[a] = K.omega[p][a];
    moved.add((K.x[p] - K.x_ref[p]).squaredNorm());
  }
  part[kSlotMoved] = moved.d1;
  part[kSlotMoved2] = moved.d2;
  part[kSlotBadForce] = bad_force;
  part[kSlotBadMotion] = bad_motion;
}

// Lowest particle flagged in `slot` over the blocks, −1 none.
std::int64_t lowest_flagged(const Kernel& K, std::size_t slot) {
  for (std::size_t b = 0; b < K.nb; ++b)
    if (K.blk[b * kStride + slot] >= 0.0) return static_cast<std::int64_t>(K.blk[b * kStride + slot]);
  return -1;
}

bool any_block(const Kernel& K, std::size_t slot) {
  for (std::size_t b = 0; b < K.nb; ++b)
    if (K.blk[b * kStride + slot] > 0.0) return true;
  return false;
}

// The neighbour list needs a rebuild: the two largest displacements over the blocks.
bool list_outdated(const Kernel& K) {
  LargestTwo top;
  for (std::size_t b = 0; b < K.nb; ++b) {
    top.add(K.blk[b * kStride + kSlotMoved]);
    top.add(K.blk[b * kStride + kSlotMoved2]);
  }
  return top.outdated(K.skin);
}

// Crack records of the bonds broken in this step, in contact order (positions of the step),
// appended to `out` without the time, step and stage (the caller stamps them).
void record_cracks_block(const Model& model, const Kernel& K, std::size_t b, std::vector<CrackRecord>& out) {
  if (K.blk[b * kStride + kSlotBreaks] == 0.0) return;
  for (std::size_t i = b * kBlock; i < block_end(K, b); ++i)
    for (std::int32_t kk = K.offset[i]; kk < K.offset[i + 1]; ++kk) {
      const auto k = static_cast<std::size_t>(kk);
      const std::uint8_t fl = K.flags[k];
      if (!(fl & (kJustBrokeTensile | kJustBrokeShear))) continue;
      K.flags[k] = static_cast<std::uint8_t>(fl & ~(kJustBrokeTensile | kJustBrokeShear));
      const auto j = static_cast<std::size_t>(K.cj[k]);
      const Vec3 d = K.x[j] - K.x[i];
      const double dist = d.norm();
      const Vec3 nrm = d / dist;
      const double pen = K.radius[i] + K.radius[j] - dist;
      CrackRecord cr;
      cr.point = K.x[i] + (K.radius[i] - 0.5 * pen) * nrm;
      cr.normal = nrm;
      cr.mode = (fl & kJustBrokeTensile) ? CrackMode::kTensile : CrackMode::kShear;
      cr.bond = K.cbond[k];
      cr.area_m2 = model.bond_area[static_cast<std::size_t>(cr.bond)];
      cr.material = K.material[i];
      cr.aggregate = model.aggregate[i];
      cr.i = static_cast<std::int32_t>(i);
      cr.j = static_cast<std::int32_t>(j);
      out.push_back(cr);
    }
}

// Appends records of this step to the state's crack list, stamped with its time and step.
void append_cracks(State& s, const CrackRecord* first, const CrackRecord* last) {
  for (; first != last; ++first) {
    CrackRecord cr = *first;
    cr.time_s = s.time_s;
    cr.step = s.step;
    cr.stage = s.stage;
    s.cracks.push_back(cr);
  }
}

// A particle of the step had a non-finite resultant or a runaway motion.
bool step_failed(const Kernel& K) {
  return lowest_flagged(K, kSlotBadForce) >= 0 || lowest_flagged(K, kSlotBadMotion) >= 0;
}

// Resultants and leapfrog step of the particles of block b.
void advance_block(const Kernel& K, std::size_t b, double* part) {
#ifdef DRILOS_DEM_SIMD
  particle_block_simd(K, b, part);
#else
  particle_block(K, b, part, true);
#endif
}

// Wall totals of the step, in block order.
void sum_walls(State& s, const Kernel& K) {
  for (Wall& w : s.walls) w.force_N = w.stiffness_N_m = w.elastic_energy_J = 0.0, w.n_contacts = 0;
  for (std::size_t b = 0; b < K.nb; ++b) {
    const double* part = K.blk + b * kStride;
    for (int q = 0; q < K.n_walls; ++q) {
      Wall& w = s.walls[static_cast<std::size_t>(K.walls[q].index)];
      const double* pw = part + static_cast<std::size_t>(K.walls[q].index) * 4;
      w.force_N += pw[0];
      w.stiffness_N_m += pw[1];
      w.elastic_energy_J += pw[2];
      w.n_contacts += static_cast<int>(pw[3]);
    }
  }
}

[[noreturn]] void force_fail(State& s, std::size_t p) {
  const Vec3& x = s.position[p];
  health_fail(s, "contact_forces", static_cast<std::int64_t>(p),
              "non-finite force or torque (position " + std::to_string(x.x()) + ", " + std::to_string(x.y()) + ", " +
                  std::to_string(x.z()) + " m)");
}
}  // namespace detail
}  // namespace drilos::core
