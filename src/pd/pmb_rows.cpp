#include "pd/pmb_rows.h"

#include <cmath>
#include <cstdlib>

namespace PDEM {

namespace {

// One offset of one row: point t of the row and its partner t + offset. The forces on the row's
// own points go to a separate accumulator (a) so that the partner updates of small offsets do not
// alias them; the pointers are restrict parameters so that the compiler vectorises without
// run-time overlap checks. Returns sum 1/2 k s^2 (0 without WITH_ENERGY: most steps need no
// energy, and its tally is 5% of the loop); `lost` counts intact bonds past s0.
// Always inlined into the entry points below, which compile it for different instruction sets.
#define PDEM_SWEEP_ARGS                                                                                       \
  int n, const RowOffset &o, const double *__restrict xi, const double *__restrict yi,                        \
      const double *__restrict zi, const double *__restrict xj, const double *__restrict yj,                 \
      const double *__restrict zj, const double *__restrict intact, double *__restrict ax,                   \
      double *__restrict ay, double *__restrict az, double *__restrict fxj, double *__restrict fyj,          \
      double *__restrict fzj, double &lost_out
template <bool WITH_ENERGY>
[[gnu::always_inline]] inline double sweep_offset(PDEM_SWEEP_ARGS)
{
  const double k_over_xi = o.stiffness_length * o.inv_ref_length, inv = o.inv_ref_length, s0 = o.crit_stretch;
  double sum_s2 = 0.0, lost = 0.0;
#pragma omp simd reduction(+ : sum_s2, lost)
  for (int t = 0; t < n; t++) {
    const double dx = xj[t] - xi[t], dy = yj[t] - yi[t], dz = zj[t] - zi[t];
    const double rr = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double s = rr * inv - 1.0;
    const double was = intact[t];
    const double live = s > s0 ? 0.0 : was;
    lost += was - live;
    const double fr = live * (k_over_xi * s) / rr;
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
#define PDEM_SWEEP_PASS n, o, xi, yi, zi, xj, yj, zj, intact, ax, ay, az, fxj, fyj, fzj, lost_out

// The portable build (SSE2 on x86-64).
template <bool WITH_ENERGY>
double sweep_portable(PDEM_SWEEP_ARGS)
{
  return sweep_offset<WITH_ENERGY>(PDEM_SWEEP_PASS);
}

using Sweep = double (*)(PDEM_SWEEP_ARGS);

#if defined(__GNUC__) && defined(__x86_64__)
// The same loop for CPUs with AVX2 and FMA, chosen at run time. FMA is what pays: on the
// development machine (AMD Zen 1) the row loop of tools/bench/bond_loop_floor.cpp takes 7.0 ns
// per bond in SSE2, 5.6 with AVX2 alone and 4.2 with AVX2 + FMA. This file is built with
// -ffp-contract=fast: each bond's force is used once, with opposite signs at its two ends, so the
// contracted arithmetic keeps momentum to round-off (bonds evaluated from both sides, to ghosts,
// stay in the general list, which is built without contraction).
template <bool WITH_ENERGY>
__attribute__((target("avx2,fma"))) double sweep_avx2_fma(PDEM_SWEEP_ARGS)
{
  return sweep_offset<WITH_ENERGY>(PDEM_SWEEP_PASS);
}

bool use_avx2_fma()
{
  // PDEM_ROWS_PORTABLE=1 keeps the portable loop (same-machine A/B timing, bitwise comparisons).
  static const bool yes = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") &&
      !std::getenv("PDEM_ROWS_PORTABLE");
  return yes;
}

Sweep pick_sweep(bool with_energy)
{
  if (use_avx2_fma()) return with_energy ? &sweep_avx2_fma<true> : &sweep_avx2_fma<false>;
  return with_energy ? &sweep_portable<true> : &sweep_portable<false>;
}
#else
Sweep pick_sweep(bool with_energy) { return with_energy ? &sweep_portable<true> : &sweep_portable<false>; }
#endif
#undef PDEM_SWEEP_ARGS
#undef PDEM_SWEEP_PASS

}    // namespace

double row_bond_forces(const RowBonds &bonds, const double *x, const double *y, const double *z, double *fx,
                       double *fy, double *fz, std::vector<std::pair<int, int>> &over_limit, bool with_energy)
{
  const Sweep sweep = pick_sweep(with_energy);
  double energy = 0.0;
  std::vector<double> own(3 * 64);
  for (int r = 0; r < static_cast<int>(bonds.rows.size()); r++) {
    const Row &row = bonds.rows[r];
    const int n = row.length, i0 = row.start;
    if (static_cast<int>(own.size()) < 3 * n) own.resize(3 * n);
    double *ax = own.data(), *ay = ax + n, *az = ay + n;
    for (int t = 0; t < 3 * n; t++) ax[t] = 0.0;
    for (int q = 0; q < row.noffsets; q++) {
      const RowOffset &o = bonds.offsets[row.first_offset + q];
      const int j0 = i0 + o.offset;
      double lost = 0.0;
      energy += sweep(n, o, x + i0, y + i0, z + i0, x + j0, y + j0, z + j0,
                             bonds.intact.data() + row.first_bond + static_cast<long>(q) * n, ax, ay, az, fx + j0,
                             fy + j0, fz + j0, lost);
      if (lost > 0.0) over_limit.emplace_back(r, q);
    }
    for (int t = 0; t < n; t++) {
      fx[i0 + t] += ax[t];
      fy[i0 + t] += ay[t];
      fz[i0 + t] += az[t];
    }
  }
  return energy;
}


}    // namespace PDEM
