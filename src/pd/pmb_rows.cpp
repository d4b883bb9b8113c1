#include "pd/pmb_rows.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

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
#define PDEM_SWEEP_ARGS                                                                                       \
  int n, const RowOffset &o, const double *__restrict xi, const double *__restrict yi,                        \
      const double *__restrict zi, const double *__restrict xj, const double *__restrict yj,                 \
      const double *__restrict zj, double *__restrict intact, double *__restrict ax, double *__restrict ay,  \
      double *__restrict az, double *__restrict fxj, double *__restrict fyj, double *__restrict fzj,         \
      const double *__restrict raise_i, const double *__restrict raise_j, double *__restrict ra,             \
      double *__restrict raise_next_j, double &lost_out
template <bool WITH_ENERGY, bool ALPHA>
[[gnu::always_inline]] inline double sweep_offset(PDEM_SWEEP_ARGS)
{
  const double k_over_xi = o.stiffness_length * o.inv_ref_length, inv = o.inv_ref_length, s0 = o.crit_stretch;
  const double alpha = o.alpha;
  double sum_s2 = 0.0, lost = 0.0;
#pragma omp simd reduction(+ : sum_s2, lost)
  for (int t = 0; t < n; t++) {
    const double dx = xj[t] - xi[t], dy = yj[t] - yi[t], dz = zj[t] - zi[t];
    const double rr = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double s = rr * inv - 1.0;
    const double was = intact[t];
    double limit = s0;
    if (ALPHA) {
      // As the general loop: the raise counts the bond's stretch if it was intact, even if it breaks now.
      // Value selects, not std::max/min: those return references, which GCC does not vectorise.
      const double raise = was > 0.0 ? -alpha * s : -HUGE_VAL;
      const double own = ra[t], partner = raise_next_j[t], ri = raise_i[t], rj = raise_j[t];
      ra[t] = own > raise ? own : raise;
      raise_next_j[t] = partner > raise ? partner : raise;
      limit = s0 + (ri < rj ? ri : rj);
    }
    const double live = s > limit ? 0.0 : was;
    intact[t] = live;
    lost += was - live;
    // A hole's partner is any point, possibly (fragments) at the same place: rr may be 0, and the
    // zero numerator over a positive floor keeps its force 0 (the floor changes no real bond).
    const double fr = live * (k_over_xi * s) / (rr > 1e-300 ? rr : 1e-300);
    if (WITH_ENERGY) sum_s2 += live * (s * s);
    ax[t] += fr * dx;
    ay[t] += fr * dy;
    az[t] += fr * dz;
    fxj[t] -= fr * dx;
    fyj[t] -= fr * dy;
    fzj[t] -= fr * dz;
  }
  lost_out += lost;
  return 0.5 * o.stiffness_length * sum_s2;
}
#define PDEM_SWEEP_PASS \
  n, o, xi, yi, zi, xj, yj, zj, intact, ax, ay, az, fxj, fyj, fzj, raise_i, raise_j, ra, raise_next_j, lost_out

// The portable build (SSE2 on x86-64).
template <bool WITH_ENERGY, bool ALPHA>
double sweep_portable(PDEM_SWEEP_ARGS)
{
  return sweep_offset<WITH_ENERGY, ALPHA>(PDEM_SWEEP_PASS);
}

using Sweep = double (*)(PDEM_SWEEP_ARGS);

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
  return sweep_offset<WITH_ENERGY, ALPHA>(PDEM_SWEEP_PASS);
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

Sweep pick_sweep(bool with_energy, bool alpha)
{
#if defined(__GNUC__) && defined(__x86_64__)
  if (use_avx2_fma()) {
    if (alpha) return with_energy ? &sweep_avx2_fma<true, true> : &sweep_avx2_fma<false, true>;
    return with_energy ? &sweep_avx2_fma<true, false> : &sweep_avx2_fma<false, false>;
  }
#endif
  if (alpha) return with_energy ? &sweep_portable<true, true> : &sweep_portable<false, true>;
  return with_energy ? &sweep_portable<true, false> : &sweep_portable<false, false>;
}
#undef PDEM_SWEEP_ARGS
#undef PDEM_SWEEP_PASS

}    // namespace

double row_bond_forces(RowBonds &bonds, const RowPoints &p, std::vector<std::pair<int, int>> &over_limit,
                       bool with_energy)
{
  const bool alpha = bonds.any_alpha;
  const Sweep sweep = pick_sweep(with_energy, alpha);
  double energy = 0.0;
  std::vector<double> own(4 * 64);
  for (int r = 0; r < static_cast<int>(bonds.rows.size()); r++) {
    const Row &row = bonds.rows[r];
    const int n = row.length, i0 = row.start;
    if (static_cast<int>(own.size()) < 4 * n) own.resize(4 * n);
    double *ax = own.data(), *ay = ax + n, *az = ay + n, *ra = az + n;
    for (int t = 0; t < 3 * n; t++) ax[t] = 0.0;
    if (alpha)
      for (int t = 0; t < n; t++) ra[t] = -HUGE_VAL;
    for (int q = 0; q < row.noffsets; q++) {
      const RowOffset &o = bonds.offsets[row.first_offset + q];
      const int j0 = i0 + o.offset;
      double lost = 0.0;
      energy += sweep(n, o, p.x + i0, p.y + i0, p.z + i0, p.x + j0, p.y + j0, p.z + j0,
                      bonds.intact.data() + row.first_bond + static_cast<long>(q) * n, ax, ay, az, p.fx + j0,
                      p.fy + j0, p.fz + j0, alpha ? p.raise + i0 : nullptr, alpha ? p.raise + j0 : nullptr, ra,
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

}    // namespace PDEM
