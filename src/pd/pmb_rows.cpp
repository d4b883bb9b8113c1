#include "pd/pmb_rows.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <type_traits>

namespace PDEM {

namespace {

// One offset of one row: point t of the row and its partner t + offset. The forces on the row's
// own points go to separate accumulators (a, and ra for alpha's raise) so that the partner updates
// of small offsets do not alias them; the pointers are restrict parameters so that the compiler
// vectorises without run-time overlap checks. Returns sum 1/2 k s^2 (0 without WITH_ENERGY: most
// steps need no energy, and its tally is 5% of the loop); `lost` counts bonds that break now.
// The loop stores each bond's intact flag back: the break decision is made once, here, and the
// caller breaks exactly the bonds whose flag went to 0 (a recomputation could round differently).
// Always inlined into the entry points below, which compile it for different instruction sets.
#define PDEM_SWEEP_ARGS_OF(R)                                                                                 \
  int n, const RowOffset &o, const R *__restrict xi, const R *__restrict yi, const R *__restrict zi,          \
      const R *__restrict xj, const R *__restrict yj, const R *__restrict zj, R *__restrict intact,          \
      R *__restrict ax, R *__restrict ay, R *__restrict az, R *__restrict fxj, R *__restrict fyj,            \
      R *__restrict fzj, const R *__restrict raise_i, const R *__restrict raise_j, R *__restrict ra,         \
      R *__restrict raise_next_j, double &lost_out
#define PDEM_SWEEP_ARGS PDEM_SWEEP_ARGS_OF(double)
// Mixed precision (pmb_rows.h): Real = float and xi..zj hold displacements u, not positions.
#define PDEM_SWEEP_ARGS_MIXED PDEM_SWEEP_ARGS_OF(float)
template <class Real, bool WITH_ENERGY, bool ALPHA>
[[gnu::always_inline]] inline double sweep_offset(PDEM_SWEEP_ARGS_OF(Real))
{
  constexpr bool MIXED = std::is_same_v<Real, float>;
  // Mixed: the reference bond of the row and |xi| of that single-precision vector itself, so that
  // the stretch is exactly 0 at eta = 0.
  const Real ex = o.ref[0], ey = o.ref[1], ez = o.ref[2];
  const Real len = std::sqrt(ex * ex + ey * ey + ez * ez);
  const Real inv = MIXED ? Real(1) / len : static_cast<Real>(o.inv_ref_length);
  const Real k_over_xi = static_cast<Real>(o.stiffness_length * o.inv_ref_length);
  const Real s0 = static_cast<Real>(o.crit_stretch), alpha = static_cast<Real>(o.alpha);
  const Real r_floor = MIXED ? Real(1e-30) : Real(1e-300);
  Real sum_s2 = 0, lost = 0;
#pragma omp simd reduction(+ : sum_s2, lost)
  for (int t = 0; t < n; t++) {
    Real dx, dy, dz, rr, s;
    if constexpr (MIXED) {
      const Real hx = xj[t] - xi[t], hy = yj[t] - yi[t], hz = zj[t] - zi[t];
      dx = ex + hx, dy = ey + hy, dz = ez + hz;
      rr = std::sqrt(dx * dx + dy * dy + dz * dz);
      // r^2 - xi^2 = 2 xi.eta + eta.eta, without the cancellation of the difference of squares.
      const Real grown = hx * (2 * ex + hx) + hy * (2 * ey + hy) + hz * (2 * ez + hz);
      s = grown * inv / (rr + len);
    } else {
      dx = xj[t] - xi[t], dy = yj[t] - yi[t], dz = zj[t] - zi[t];
      rr = std::sqrt(dx * dx + dy * dy + dz * dz);
      s = rr * inv - 1;
    }
    const Real was = intact[t];
    Real limit = s0;
    if (ALPHA) {
      // As the general loop: the raise counts the bond's stretch if it was intact, even if it breaks now.
      // Value selects, not std::max/min: those return references, which GCC does not vectorise.
      const Real raise = was > 0 ? -alpha * s : -std::numeric_limits<Real>::infinity();
      const Real own = ra[t], partner = raise_next_j[t], ri = raise_i[t], rj = raise_j[t];
      ra[t] = own > raise ? own : raise;
      raise_next_j[t] = partner > raise ? partner : raise;
      limit = s0 + (ri < rj ? ri : rj);
    }
    const Real live = s > limit ? 0 : was;
    intact[t] = live;
    lost += was - live;
    // A hole's partner is any point, possibly (fragments) at the same place: rr may be 0, and the
    // zero numerator over a positive floor keeps its force 0 (the floor changes no real bond).
    const Real fr = live * (k_over_xi * s) / (rr > r_floor ? rr : r_floor);
    if (WITH_ENERGY) sum_s2 += live * (s * s);
    ax[t] += fr * dx;
    ay[t] += fr * dy;
    az[t] += fr * dz;
    fxj[t] -= fr * dx;
    fyj[t] -= fr * dy;
    fzj[t] -= fr * dz;
  }
  lost_out += lost;
  return 0.5 * o.stiffness_length * static_cast<double>(sum_s2);
}
#define PDEM_SWEEP_PASS \
  n, o, xi, yi, zi, xj, yj, zj, intact, ax, ay, az, fxj, fyj, fzj, raise_i, raise_j, ra, raise_next_j, lost_out

// The portable build (SSE2 on x86-64).
template <bool WITH_ENERGY, bool ALPHA>
double sweep_portable(PDEM_SWEEP_ARGS)
{
  return sweep_offset<double, WITH_ENERGY, ALPHA>(PDEM_SWEEP_PASS);
}
template <bool WITH_ENERGY, bool ALPHA>
double sweep_portable_mixed(PDEM_SWEEP_ARGS_MIXED)
{
  return sweep_offset<float, WITH_ENERGY, ALPHA>(PDEM_SWEEP_PASS);
}

using Sweep = double (*)(PDEM_SWEEP_ARGS);
using SweepMixed = double (*)(PDEM_SWEEP_ARGS_MIXED);

#if defined(__GNUC__) && defined(__x86_64__)
// The same loop for CPUs with AVX2 and FMA, chosen at run time. FMA is what pays: on the
// development machine (AMD Zen 1) the row loop of tools/bench/bond_loop_floor.cpp takes 7.0 ns
// per bond in SSE2, 5.6 with AVX2 alone and 4.2 with AVX2 + FMA. This file is built with
// -ffp-contract=fast: each bond's force is used once, with opposite signs at its two ends, so the
// contracted arithmetic keeps momentum to round-off (bonds evaluated from both sides, to ghosts,
// stay in the general list, which is built without contraction).
template <bool WITH_ENERGY, bool ALPHA>
__attribute__((target("avx2,fma"))) double sweep_avx2_fma(PDEM_SWEEP_ARGS)
{
  return sweep_offset<double, WITH_ENERGY, ALPHA>(PDEM_SWEEP_PASS);
}
template <bool WITH_ENERGY, bool ALPHA>
__attribute__((target("avx2,fma"))) double sweep_avx2_fma_mixed(PDEM_SWEEP_ARGS_MIXED)
{
  return sweep_offset<float, WITH_ENERGY, ALPHA>(PDEM_SWEEP_PASS);
}

bool use_avx2_fma()
{
  // PDEM_ROWS_PORTABLE=1 keeps the portable loop (same-machine A/B timing, bitwise comparisons).
  static const bool yes = [] {
    __builtin_cpu_init();    // in case this runs before libgcc's own initialiser
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") && !std::getenv("PDEM_ROWS_PORTABLE");
  }();
  return yes;
}
#else
bool use_avx2_fma() { return false; }
#endif

// One of the four (energy, alpha) instances of a sweep template, for this CPU.
#if defined(__GNUC__) && defined(__x86_64__)
#define PDEM_PICK(fast, portable)                                                                   \
  if (use_avx2_fma()) {                                                                             \
    if (alpha) return with_energy ? &fast<true, true> : &fast<false, true>;                         \
    return with_energy ? &fast<true, false> : &fast<false, false>;                                  \
  }                                                                                                 \
  if (alpha) return with_energy ? &portable<true, true> : &portable<false, true>;                   \
  return with_energy ? &portable<true, false> : &portable<false, false>
#else
#define PDEM_PICK(fast, portable)                                                                   \
  if (alpha) return with_energy ? &portable<true, true> : &portable<false, true>;                   \
  return with_energy ? &portable<true, false> : &portable<false, false>
#endif
Sweep pick_sweep(const RowPoints &, bool with_energy, bool alpha) { PDEM_PICK(sweep_avx2_fma, sweep_portable); }
SweepMixed pick_sweep(const RowPointsMixed &, bool with_energy, bool alpha)
{
  PDEM_PICK(sweep_avx2_fma_mixed, sweep_portable_mixed);
}
#undef PDEM_PICK
#undef PDEM_SWEEP_ARGS
#undef PDEM_SWEEP_ARGS_MIXED
#undef PDEM_SWEEP_ARGS_OF
#undef PDEM_SWEEP_PASS

double *flags_of(RowBonds &bonds, const RowPoints &) { return bonds.intact.data(); }
float *flags_of(RowBonds &bonds, const RowPointsMixed &) { return bonds.intact_mixed.data(); }

// The rows, one offset at a time, for either precision (Real: the points' arrays).
template <class Real, class Points>
double sweep_rows(RowBonds &bonds, const Points &p, std::vector<std::pair<int, int>> &over_limit, bool with_energy)
{
  const bool alpha = bonds.any_alpha;
  const auto sweep = pick_sweep(p, with_energy, alpha);
  Real *const flags = flags_of(bonds, p);
  double energy = 0.0;
  std::vector<Real> own(4 * 64);
  for (int r = 0; r < static_cast<int>(bonds.rows.size()); r++) {
    const Row &row = bonds.rows[r];
    const int n = row.length, i0 = row.start;
    if (static_cast<int>(own.size()) < 4 * n) own.resize(4 * n);
    Real *ax = own.data(), *ay = ax + n, *az = ay + n, *ra = az + n;
    for (int t = 0; t < 3 * n; t++) ax[t] = 0;
    if (alpha)
      for (int t = 0; t < n; t++) ra[t] = -std::numeric_limits<Real>::infinity();
    for (int q = 0; q < row.noffsets; q++) {
      const RowOffset &o = bonds.offsets[row.first_offset + q];
      const int j0 = i0 + o.offset;
      double lost = 0.0;
      energy += sweep(n, o, p.x + i0, p.y + i0, p.z + i0, p.x + j0, p.y + j0, p.z + j0,
                      flags + row.first_bond + static_cast<long>(q) * n, ax, ay, az, p.fx + j0, p.fy + j0,
                      p.fz + j0, alpha ? p.raise + i0 : nullptr, alpha ? p.raise + j0 : nullptr, ra,
                      alpha ? p.raise_next + j0 : nullptr, lost);
      if (lost > 0.0) over_limit.emplace_back(r, q);
    }
    for (int t = 0; t < n; t++) {
      p.fx[i0 + t] += ax[t];
      p.fy[i0 + t] += ay[t];
      p.fz[i0 + t] += az[t];
    }
    if (alpha)
      for (int t = 0; t < n; t++) p.raise_next[i0 + t] = std::max(p.raise_next[i0 + t], ra[t]);
  }
  return energy;
}

}    // namespace

double row_bond_forces(RowBonds &bonds, const RowPoints &p, std::vector<std::pair<int, int>> &over_limit,
                       bool with_energy)
{
  return sweep_rows<double>(bonds, p, over_limit, with_energy);
}

double row_bond_forces(RowBonds &bonds, const RowPointsMixed &p, std::vector<std::pair<int, int>> &over_limit,
                       bool with_energy)
{
  return sweep_rows<float>(bonds, p, over_limit, with_energy);
}

void RowBonds::use_mixed_flags()
{
  intact_mixed.assign(intact.begin(), intact.end());
  std::vector<double>().swap(intact);
}

}    // namespace PDEM
