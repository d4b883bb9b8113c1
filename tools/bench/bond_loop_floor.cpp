// What bounds the PMB bond loop on this machine: the same half-bond loop over a lattice cube,
// timed with parts of its work taken away, and the arithmetic alone on data that stays in L1.
// Not a test and not part of the plugin (no LAMMPS): tools/bench_suite.py builds and runs it.
//
//   c++ -O3 -fno-math-errno -fno-trapping-math -fopenmp-simd tools/bench/bond_loop_floor.cpp
//   ./a.out [points per edge, default 40]
//
// Each figure is ns per bond per evaluation, the best of 5 timings of 10 evaluations.
//   list               the plugin's loop shape: partners by index (gather of x_j), force on both
//                      ends (scatter to f_j), sqrt and division, break test, energy tally
//   list, r^2 for r    the same with sqrt and division replaced by multiplications (wrong
//                      forces): what memory traffic, gathers and scatters cost by themselves
//   list, no f_j       forces on i only (no scatter): the scatter's share
//   rows               partners at constant offsets along lattice rows, coordinates in separate
//                      arrays, loops the compiler vectorises (a lattice-stencil kernel)
//   arithmetic, L1     the per-bond arithmetic of `rows` on 256 contiguous bonds that stay in
//                      the L1 cache: the floor of the floating-point units
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <vector>

namespace {

struct Bond {    // as the plugin's compiled list: 32 bytes
  int j;
  int slots;
  double inv_xi, stiffness, crit;
};

enum class Variant { full, no_sqrt, no_scatter };

template <Variant V>
double list_loop(int n, const std::vector<int> &first, const std::vector<Bond> &bonds, const double *x, double *f)
{
  double energy = 0.0;
  for (int i = 0; i < n; i++) {
    const double xi = x[3 * i], yi = x[3 * i + 1], zi = x[3 * i + 2];
    double fx = 0.0, fy = 0.0, fz = 0.0;
    for (int b = first[i]; b < first[i + 1]; b++) {
      const Bond &bond = bonds[b];
      const int j = bond.j;
      const double dx = x[3 * j] - xi, dy = x[3 * j + 1] - yi, dz = x[3 * j + 2] - zi;
      const double r2 = dx * dx + dy * dy + dz * dz;
      const double r = V == Variant::no_sqrt ? r2 * bond.inv_xi : std::sqrt(r2);
      const double s = r * bond.inv_xi - 1.0;
      if (s > bond.crit) continue;
      const double fr = V == Variant::no_sqrt ? bond.stiffness * s * r : bond.stiffness * s / r;
      fx += fr * dx, fy += fr * dy, fz += fr * dz;
      if (V != Variant::no_scatter) f[3 * j] -= fr * dx, f[3 * j + 1] -= fr * dy, f[3 * j + 2] -= fr * dz;
      energy += bond.stiffness * s * s;
    }
    f[3 * i] += fx, f[3 * i + 1] += fy, f[3 * i + 2] += fz;
  }
  return energy;
}

// One offset of one row: points t = 0..L-1 (relative to the row start) and their partners t + off.
inline double row_sweep(int L, double stiffness, double inv_xi, double crit2, const double *__restrict xi,
                        const double *__restrict yi, const double *__restrict zi, const double *__restrict xj,
                        const double *__restrict yj, const double *__restrict zj, double *__restrict ax,
                        double *__restrict ay, double *__restrict az, double *__restrict fxj,
                        double *__restrict fyj, double *__restrict fzj)
{
  double energy = 0.0;
#pragma omp simd reduction(+ : energy)
  for (int t = 0; t < L; t++) {
    const double dx = xj[t] - xi[t], dy = yj[t] - yi[t], dz = zj[t] - zi[t];
    const double r2 = dx * dx + dy * dy + dz * dz;
    const double live = r2 <= crit2 ? 1.0 : 0.0;
    const double r = std::sqrt(r2);
    const double s = r * inv_xi - 1.0;
    const double fr = live * stiffness * s / r;
    energy += live * s * s;
    ax[t] += fr * dx, ay[t] += fr * dy, az[t] += fr * dz;
    fxj[t] -= fr * dx, fyj[t] -= fr * dy, fzj[t] -= fr * dz;
  }
  return stiffness * energy;
}

struct Offset {
  int off;
  double stiffness, inv_xi, crit2;
};
struct Row {
  int start, length, first_offset, offsets;
};

double rows_loop(const std::vector<Row> &rows, const std::vector<Offset> &offsets, const double *X, const double *Y,
                 const double *Z, double *FX, double *FY, double *FZ)
{
  double energy = 0.0;
  std::vector<double> ax, ay, az;
  for (const Row &row : rows) {
    ax.assign(row.length, 0.0), ay.assign(row.length, 0.0), az.assign(row.length, 0.0);
    const int i0 = row.start;
    for (int o = 0; o < row.offsets; o++) {
      const Offset &p = offsets[row.first_offset + o];
      const int j0 = i0 + p.off;
      energy += row_sweep(row.length, p.stiffness, p.inv_xi, p.crit2, X + i0, Y + i0, Z + i0, X + j0, Y + j0, Z + j0,
                          ax.data(), ay.data(), az.data(), FX + j0, FY + j0, FZ + j0);
    }
    for (int t = 0; t < row.length; t++) FX[i0 + t] += ax[t], FY[i0 + t] += ay[t], FZ[i0 + t] += az[t];
  }
  return energy;
}

double best_ns_per_bond(long nbonds, const std::function<double()> &evaluate)
{
  double best = HUGE_VAL, sink = 0.0;
  for (int rep = 0; rep < 5; rep++) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < 10; k++) sink += evaluate();
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    best = std::min(best, s / 10 / nbonds * 1e9);
  }
  if (sink == 12345.678) std::printf(" ");    // keep the results alive
  return best;
}

}    // namespace

int main(int argc, char **argv)
{
  const int N = argc > 1 ? std::atoi(argv[1]) : 40, m = 3;    // horizon 3 spacings, as the cylinder
  const double h = 5e-4, k = 1e3;
  const int n = N * N * N;
  auto id = [N](int a, int b, int c) { return (c * N + b) * N + a; };
  std::vector<double> x(3 * n), f(3 * n, 0.0), X(n), Y(n), Z(n), FX(n, 0.0), FY(n, 0.0), FZ(n, 0.0);
  for (int c = 0; c < N; c++)
    for (int b = 0; b < N; b++)
      for (int a = 0; a < N; a++) {
        const int i = id(a, b, c);
        // A small deterministic perturbation: stretches of order 1e-5, nothing breaks.
        X[i] = x[3 * i] = h * (a + 1e-5 * ((7 * i) % 11));
        Y[i] = x[3 * i + 1] = h * (b + 1e-5 * ((5 * i) % 13));
        Z[i] = x[3 * i + 2] = h * (c + 1e-5 * ((3 * i) % 7));
      }
  struct Step {
    int a, b, c;
  };
  std::vector<Step> half;    // lattice steps to partners later in creation order
  for (int c = -m; c <= m; c++)
    for (int b = -m; b <= m; b++)
      for (int a = -m; a <= m; a++) {
        const int q = a * a + b * b + c * c;
        if (q > 0 && q <= m * m && (c * N + b) * N + a > 0) half.push_back({a, b, c});
      }
  std::vector<int> first(n + 1);
  std::vector<Bond> bonds;
  for (int c = 0; c < N; c++)
    for (int b = 0; b < N; b++)
      for (int a = 0; a < N; a++) {
        first[id(a, b, c)] = static_cast<int>(bonds.size());
        for (const Step &s : half) {
          const int A = a + s.a, B = b + s.b, C = c + s.c;
          if (A < 0 || B < 0 || C < 0 || A >= N || B >= N || C >= N) continue;
          const double xi = h * std::sqrt(double(s.a * s.a + s.b * s.b + s.c * s.c));
          bonds.push_back({id(A, B, C), 0, 1.0 / xi, k, 5e-4});
        }
      }
  first[n] = static_cast<int>(bonds.size());
  // Rows: the interior of each lattice row along x, partners at constant index offsets.
  std::vector<Row> rows;
  std::vector<Offset> offsets;
  long row_bonds = 0;
  for (int c = 0; c < N; c++)
    for (int b = 0; b < N; b++) {
      Row row{id(m, b, c), N - 2 * m, static_cast<int>(offsets.size()), 0};
      for (const Step &s : half) {
        if (b + s.b < 0 || c + s.c < 0 || b + s.b >= N || c + s.c >= N) continue;
        const double xi = h * std::sqrt(double(s.a * s.a + s.b * s.b + s.c * s.c));
        offsets.push_back({(s.c * N + s.b) * N + s.a, k, 1.0 / xi, std::pow(xi * (1.0 + 5e-4), 2)});
        row.offsets++;
      }
      row_bonds += static_cast<long>(row.offsets) * row.length;
      rows.push_back(row);
    }
  // The arithmetic alone: 256 bonds whose 12 arrays (2 KB each, 24 KB) stay in the L1 cache.
  const int L1n = 256;
  std::vector<double> l1(12 * L1n);
  for (int t = 0; t < 6 * L1n; t++) l1[t] = h * (1.0 + 1e-5 * (t % 17)) * (t < 3 * L1n ? 0.0 : 1.0) + 1e-6 * (t % 5);

  const long nb = static_cast<long>(bonds.size());
  std::printf("cube of %d points, %ld bonds (%.1f per point), %zu bytes per listed bond\n", n, nb, double(nb) / n,
              sizeof(Bond));
  std::printf("list             %6.2f ns/bond\n",
              best_ns_per_bond(nb, [&] { return list_loop<Variant::full>(n, first, bonds, x.data(), f.data()); }));
  std::printf("list, r^2 for r  %6.2f ns/bond\n",
              best_ns_per_bond(nb, [&] { return list_loop<Variant::no_sqrt>(n, first, bonds, x.data(), f.data()); }));
  std::printf("list, no f_j     %6.2f ns/bond\n",
              best_ns_per_bond(nb, [&] { return list_loop<Variant::no_scatter>(n, first, bonds, x.data(), f.data()); }));
  std::printf("rows             %6.2f ns/bond (%ld interior bonds)\n",
              best_ns_per_bond(row_bonds, [&] {
                return rows_loop(rows, offsets, X.data(), Y.data(), Z.data(), FX.data(), FY.data(), FZ.data());
              }),
              row_bonds);
  std::vector<double> acc(3 * L1n, 0.0);
  std::printf("arithmetic, L1   %6.2f ns/bond\n", best_ns_per_bond(L1n * 4000L, [&] {
                double e = 0.0;
                for (int rep = 0; rep < 4000; rep++)
                  e += row_sweep(L1n, k, 2e3, 1.0, &l1[0], &l1[L1n], &l1[2 * L1n], &l1[3 * L1n], &l1[4 * L1n],
                                 &l1[5 * L1n], &acc[0], &acc[L1n], &acc[2 * L1n], &l1[6 * L1n], &l1[7 * L1n],
                                 &l1[8 * L1n]);
                return e;
              }));
  return 0;
}
