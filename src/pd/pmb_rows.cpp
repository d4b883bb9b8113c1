#include "pd/pmb_rows.h"

#include <cmath>

namespace PDEM {

namespace {

// One offset of one row: point t of the row and its partner t + offset. The forces on the row's
// own points go to a separate accumulator (a) so that the partner updates of small offsets do not
// alias them; the pointers are restrict parameters so that the compiler vectorises without
// run-time overlap checks. Returns sum 1/2 k s^2 (0 without WITH_ENERGY: most steps need no
// energy, and its tally is 5% of the loop); `lost` counts intact bonds past s0.
template <bool WITH_ENERGY>
double sweep_offset(
    int n, const RowOffset &o, const double *__restrict xi, const double *__restrict yi, const double *__restrict zi,
    const double *__restrict xj, const double *__restrict yj, const double *__restrict zj,
    const double *__restrict intact, double *__restrict ax, double *__restrict ay, double *__restrict az,
    double *__restrict fxj, double *__restrict fyj, double *__restrict fzj, double &lost_out)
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

}    // namespace

double row_bond_forces(const RowBonds &bonds, const double *x, const double *y, const double *z, double *fx,
                       double *fy, double *fz, std::vector<std::pair<int, int>> &over_limit, bool with_energy)
{
  const auto sweep = with_energy ? &sweep_offset<true> : &sweep_offset<false>;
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
