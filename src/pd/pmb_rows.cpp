#include "pd/pmb_rows.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <type_traits>

#if defined(__GNUC__) && defined(__x86_64__)
#define PDEM_ROWS_X86 1
#include <immintrin.h>
#endif

namespace PDEM {

namespace {

using OverLimit = std::vector<std::pair<int, int>>;
template <class Real> using PointsOf = std::conditional_t<std::is_same_v<Real, float>, RowPointsMixed, RowPoints>;

// One offset of one row, n <= chunk bonds: point t of the row and its partner t + offset. The
// forces on the row's own points go to separate accumulators (a, and ra for alpha's raise) so
// that the partner updates of small offsets do not alias them; the pointers are restrict so that
// the compiler vectorises without run-time overlap checks. Returns sum 1/2 k s^2 (0 without
// WITH_ENERGY: most steps need no energy, and its tally is 5% of the loop); `lost` counts bonds
// that break now. The flags come as Real, 0 or 1, from a buffer in L1 (compilers vectorise a
// byte-to-double conversion inside this loop badly), and are written back with the break
// decisions: the caller breaks exactly the bonds whose flag went to 0 (a recomputation could
// round differently). Always inlined into the entry points below, which compile it for different
// instruction sets.
template <class Real, bool WITH_ENERGY, bool ALPHA>
[[gnu::always_inline]] inline double sweep_offset(int n, const RowOffset &o, const Real *__restrict xi,
                                                  const Real *__restrict yi, const Real *__restrict zi,
                                                  const Real *__restrict xj, const Real *__restrict yj,
                                                  const Real *__restrict zj, Real *__restrict intact,
                                                  Real *__restrict ax, Real *__restrict ay, Real *__restrict az,
                                                  Real *__restrict fxj, Real *__restrict fyj, Real *__restrict fzj,
                                                  const Real *__restrict raise_i, const Real *__restrict raise_j,
                                                  Real *__restrict ra, Real *__restrict raise_next_j, Real &lost_out)
{
  constexpr bool MIXED = std::is_same_v<Real, float>;
  // Mixed (pmb_rows.h): xi..zj hold displacements u, not positions; the reference bond of the row
  // and |xi| of that single-precision vector itself, so that the stretch is exactly 0 at eta = 0.
  const Real ex = o.ref[0], ey = o.ref[1], ez = o.ref[2];
  const Real len = o.ref_length;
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

// The accumulators of a row's own points (ax, ay, az, and ra for alpha) start at 0 (-inf) and are
// added to the points' arrays after the row's last offset.
template <class Real>
[[gnu::always_inline]] inline void start_row(int n, Real *own, bool alpha)
{
  std::fill(own, own + 3 * n, Real(0));
  if (alpha) std::fill(own + 3 * n, own + 4 * n, -std::numeric_limits<Real>::infinity());
}
template <class Real>
[[gnu::always_inline]] inline void finish_row(int n, int i0, const Real *own, const PointsOf<Real> &p, bool alpha)
{
  for (int t = 0; t < n; t++) {
    p.fx[i0 + t] += own[t];
    p.fy[i0 + t] += own[n + t];
    p.fz[i0 + t] += own[2 * n + t];
  }
  if (alpha)
    for (int t = 0; t < n; t++) p.raise_next[i0 + t] = std::max(p.raise_next[i0 + t], own[3 * n + t]);
}

// One row, offset by offset, 64 bonds at a time, for the portable and AVX2 builds.
template <class Real, bool WITH_ENERGY, bool ALPHA>
[[gnu::always_inline]] inline double sweep_row(const RowBonds &bonds, int r, const PointsOf<Real> &p,
                                               std::uint8_t *flags, Real *own, OverLimit &over_limit)
{
  constexpr int chunk = 64;
  const Row &row = bonds.rows[r];
  const int n = row.length, i0 = row.start;
  Real *ax = own, *ay = ax + n, *az = ay + n, *ra = az + n;
  start_row(n, own, ALPHA);
  Real was[chunk];
  double energy = 0.0;
  for (int q = 0; q < row.noffsets; q++) {
    const RowOffset &o = bonds.offsets[row.first_offset + q];
    const int j0 = i0 + o.offset;
    std::uint8_t *const segment = flags + row.first_bond + static_cast<long>(q) * n;
    Real lost = 0;
    for (int c = 0; c < n; c += chunk) {
      const int m = std::min(chunk, n - c);
      for (int t = 0; t < m; t++) was[t] = segment[c + t];
      Real lost_here = 0;
      const int a = i0 + c, b = j0 + c;
      energy += sweep_offset<Real, WITH_ENERGY, ALPHA>(
          m, o, p.x + a, p.y + a, p.z + a, p.x + b, p.y + b, p.z + b, was, ax + c, ay + c, az + c, p.fx + b,
          p.fy + b, p.fz + b, ALPHA ? p.raise + a : nullptr, ALPHA ? p.raise + b : nullptr, ALPHA ? ra + c : nullptr,
          ALPHA ? p.raise_next + b : nullptr, lost_here);
      if (lost_here > 0)
        for (int t = 0; t < m; t++) segment[c + t] = was[t] != 0;
      lost += lost_here;
    }
    if (lost > 0) over_limit.emplace_back(r, q);
  }
  finish_row(n, i0, own, p, ALPHA);
  return energy;
}

template <class Real>
using RowSweep = double (*)(const RowBonds &, int, const PointsOf<Real> &, std::uint8_t *, Real *, OverLimit &);

#define PDEM_ROW_ARGS(Real) \
  const RowBonds &bonds, int r, const PointsOf<Real> &p, std::uint8_t *flags, Real *own, OverLimit &over_limit
template <class Real, bool WITH_ENERGY, bool ALPHA> double sweep_row_portable(PDEM_ROW_ARGS(Real))
{
  return sweep_row<Real, WITH_ENERGY, ALPHA>(bonds, r, p, flags, own, over_limit);
}

#ifdef PDEM_ROWS_X86
// The same loop for CPUs with AVX2 and FMA. FMA is what pays: on the development machine (AMD
// Zen 1) the row loop of tools/bench/bond_loop_floor.cpp takes 7.0 ns per bond in SSE2, 5.6 with
// AVX2 alone and 4.2 with AVX2 + FMA. This file is built with -ffp-contract=fast: each bond's
// force is used once, with opposite signs at its two ends, so the contracted arithmetic keeps
// momentum to round-off (bonds evaluated from both sides, to ghosts, stay in the general list,
// which is built without contraction).
template <class Real, bool WITH_ENERGY, bool ALPHA>
__attribute__((target("avx2,fma"))) double sweep_row_avx2(PDEM_ROW_ARGS(Real))
{
  return sweep_row<Real, WITH_ENERGY, ALPHA>(bonds, r, p, flags, own, over_limit);
}

// AVX-512: the same bond law on whole vectors (8 doubles or 16 floats), the flags as bit masks,
// with three changes that each paid on a Sapphire Rapids core (benchmark cylinder, double
// precision, alpha 0.25, row loop per step: AVX2 8.0 ms, these 5.1 ms):
// - 1/r from the 14-bit reciprocal-square-root estimate refined by Newton steps (two in double,
//   one in float), and the mixed stretch's 1/(r + |xi|) likewise from the reciprocal estimate:
//   the square root and the divisions share one divider unit, which bounded the loop;
// - one vector of the row's points at a time through all the row's offsets: their positions and
//   raises, and their force and raise sums, stay in registers, so that a bond costs the loads and
//   stores of its partners' values only (0.8 ms of the 5.9 that an offset-by-offset order took);
// - whole vectors also past a row's end (row_padding): their flags are read as 0, and the force
//   sums take only intact bonds' lanes (merge-masked FMA), so that forces there, whatever the
//   values read there (inf or NaN included), are written back unchanged, and raises there can
//   only grow by -inf (masked stores kept the next offset's loads of the same values from
//   forwarding). r^2 below its floor is the floor, NaN stays NaN (max takes its second operand).
#define PDEM_AVX512 "avx512f,avx512dq,avx512bw,avx512vl,avx2,fma"
// GCC 12's AVX-512 intrinsics start some vectors as self-initialised "undefined" values and warn
// about them where they are inlined.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#if !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

// (row, offset) q broke a bond: reported once per row (breaks are rare, the search short).
inline void report_over_limit(OverLimit &over_limit, size_t row_first_report, int r, int q)
{
  const std::pair<int, int> where{r, q};
  if (std::find(over_limit.begin() + static_cast<long>(row_first_report), over_limit.end(), where) == over_limit.end())
    over_limit.push_back(where);
}

template <bool WITH_ENERGY, bool ALPHA>
__attribute__((target(PDEM_AVX512))) double sweep_row_avx512_double(const RowBonds &bonds, int r, const RowPoints &p,
                                                                     std::uint8_t *flags, OverLimit &over_limit)
{
  const Row &row = bonds.rows[r];
  const int n = row.length, i0 = row.start;
  const RowOffset *const offsets = bonds.offsets.data() + row.first_offset;
  const __m512d zero = _mm512_setzero_pd(), one = _mm512_set1_pd(1.0), three_halves = _mm512_set1_pd(1.5);
  const __m512d half = _mm512_set1_pd(0.5), r2_floor = _mm512_set1_pd(1e-200);
  const __m512d no_raise = _mm512_set1_pd(-std::numeric_limits<double>::infinity());
  const size_t first_report = over_limit.size();
  __m512d energy = zero;
  for (int t = 0; t < n; t += 8) {
    const __mmask8 in_row = n - t >= 8 ? __mmask8(0xFF) : __mmask8((1u << (n - t)) - 1);
    const int a = i0 + t;
    const __m512d xi = _mm512_loadu_pd(p.x + a), yi = _mm512_loadu_pd(p.y + a), zi = _mm512_loadu_pd(p.z + a);
    const __m512d raise_i = ALPHA ? _mm512_loadu_pd(p.raise + a) : zero;
    __m512d ax = zero, ay = zero, az = zero, ra = no_raise;
    for (int q = 0; q < row.noffsets; q++) {
      const RowOffset &o = offsets[q];
      const int b = a + o.offset;
      std::uint8_t *const slot = flags + row.first_bond + static_cast<long>(q) * n + t;
      const __m512d dx = _mm512_sub_pd(_mm512_loadu_pd(p.x + b), xi);
      const __m512d dy = _mm512_sub_pd(_mm512_loadu_pd(p.y + b), yi);
      const __m512d dz = _mm512_sub_pd(_mm512_loadu_pd(p.z + b), zi);
      const __m512d r2 =
          _mm512_max_pd(r2_floor, _mm512_fmadd_pd(dx, dx, _mm512_fmadd_pd(dy, dy, _mm512_mul_pd(dz, dz))));
      const __m512d h = _mm512_mul_pd(half, r2);
      __m512d y = _mm512_rsqrt14_pd(r2);    // 1/r
      y = _mm512_mul_pd(y, _mm512_fnmadd_pd(h, _mm512_mul_pd(y, y), three_halves));
      y = _mm512_mul_pd(y, _mm512_fnmadd_pd(h, _mm512_mul_pd(y, y), three_halves));
      const __m512d s = _mm512_fmsub_pd(_mm512_mul_pd(r2, y), _mm512_set1_pd(o.inv_ref_length), one);
      const __m128i bytes = _mm_maskz_loadu_epi8(in_row, slot);
      const __mmask8 was = static_cast<__mmask8>(_mm_test_epi8_mask(bytes, bytes));
      __m512d limit = _mm512_set1_pd(o.crit_stretch);
      if (ALPHA) {
        const __m512d raise = _mm512_mask_mul_pd(no_raise, was, _mm512_set1_pd(-o.alpha), s);
        ra = _mm512_max_pd(ra, raise);
        _mm512_storeu_pd(p.raise_next + b, _mm512_max_pd(_mm512_loadu_pd(p.raise_next + b), raise));
        limit = _mm512_add_pd(limit, _mm512_min_pd(raise_i, _mm512_loadu_pd(p.raise + b)));
      }
      const __mmask8 live = was & static_cast<__mmask8>(~_mm512_cmp_pd_mask(s, limit, _CMP_GT_OQ));
      if (live != was) {
        _mm_mask_storeu_epi8(slot, in_row, _mm_maskz_mov_epi8(live, _mm_set1_epi8(1)));
        report_over_limit(over_limit, first_report, r, q);
      }
      // (k/xi) s / r per unit of the bond vector, summed for intact bonds (`live`) only.
      const __m512d fr = _mm512_mul_pd(_mm512_set1_pd(o.stiffness_length * o.inv_ref_length), _mm512_mul_pd(s, y));
      if (WITH_ENERGY) {
        const __m512d s_live = _mm512_maskz_mov_pd(live, s);
        energy = _mm512_fmadd_pd(_mm512_mul_pd(s_live, s_live), _mm512_set1_pd(0.5 * o.stiffness_length), energy);
      }
      ax = _mm512_mask3_fmadd_pd(fr, dx, ax, live);
      ay = _mm512_mask3_fmadd_pd(fr, dy, ay, live);
      az = _mm512_mask3_fmadd_pd(fr, dz, az, live);
      _mm512_storeu_pd(p.fx + b, _mm512_mask3_fnmadd_pd(fr, dx, _mm512_loadu_pd(p.fx + b), live));
      _mm512_storeu_pd(p.fy + b, _mm512_mask3_fnmadd_pd(fr, dy, _mm512_loadu_pd(p.fy + b), live));
      _mm512_storeu_pd(p.fz + b, _mm512_mask3_fnmadd_pd(fr, dz, _mm512_loadu_pd(p.fz + b), live));
    }
    _mm512_storeu_pd(p.fx + a, _mm512_add_pd(_mm512_loadu_pd(p.fx + a), ax));
    _mm512_storeu_pd(p.fy + a, _mm512_add_pd(_mm512_loadu_pd(p.fy + a), ay));
    _mm512_storeu_pd(p.fz + a, _mm512_add_pd(_mm512_loadu_pd(p.fz + a), az));
    if (ALPHA) _mm512_storeu_pd(p.raise_next + a, _mm512_max_pd(_mm512_loadu_pd(p.raise_next + a), ra));
  }
  return WITH_ENERGY ? _mm512_reduce_add_pd(energy) : 0.0;
}

// Mixed precision: u in place of x, s = (2 xi.eta + eta.eta) / (|xi| (|xi + eta| + |xi|)) as in
// sweep_offset.
template <bool WITH_ENERGY, bool ALPHA>
__attribute__((target(PDEM_AVX512))) double sweep_row_avx512_mixed(const RowBonds &bonds, int r,
                                                                    const RowPointsMixed &p, std::uint8_t *flags,
                                                                    OverLimit &over_limit)
{
  const Row &row = bonds.rows[r];
  const int n = row.length, i0 = row.start;
  const RowOffset *const offsets = bonds.offsets.data() + row.first_offset;
  const __m512 zero = _mm512_setzero_ps(), two = _mm512_set1_ps(2.0f), three_halves = _mm512_set1_ps(1.5f);
  const __m512 half = _mm512_set1_ps(0.5f), r2_floor = _mm512_set1_ps(1e-30f);
  const __m512 no_raise = _mm512_set1_ps(-std::numeric_limits<float>::infinity());
  const size_t first_report = over_limit.size();
  __m512d energy = _mm512_setzero_pd();    // the sum over offsets in double, as the other loops
  for (int t = 0; t < n; t += 16) {
    const __mmask16 in_row = n - t >= 16 ? __mmask16(0xFFFF) : __mmask16((1u << (n - t)) - 1);
    const int a = i0 + t;
    const __m512 ui = _mm512_loadu_ps(p.x + a), vi = _mm512_loadu_ps(p.y + a), wi = _mm512_loadu_ps(p.z + a);
    const __m512 raise_i = ALPHA ? _mm512_loadu_ps(p.raise + a) : zero;
    __m512 ax = zero, ay = zero, az = zero, ra = no_raise;
    for (int q = 0; q < row.noffsets; q++) {
      const RowOffset &o = offsets[q];
      const int b = a + o.offset;
      std::uint8_t *const slot = flags + row.first_bond + static_cast<long>(q) * n + t;
      const __m512 ex = _mm512_set1_ps(o.ref[0]), ey = _mm512_set1_ps(o.ref[1]), ez = _mm512_set1_ps(o.ref[2]);
      const __m512 hx = _mm512_sub_ps(_mm512_loadu_ps(p.x + b), ui);
      const __m512 hy = _mm512_sub_ps(_mm512_loadu_ps(p.y + b), vi);
      const __m512 hz = _mm512_sub_ps(_mm512_loadu_ps(p.z + b), wi);
      const __m512 dx = _mm512_add_ps(ex, hx), dy = _mm512_add_ps(ey, hy), dz = _mm512_add_ps(ez, hz);
      const __m512 r2 =
          _mm512_max_ps(r2_floor, _mm512_fmadd_ps(dx, dx, _mm512_fmadd_ps(dy, dy, _mm512_mul_ps(dz, dz))));
      __m512 y = _mm512_rsqrt14_ps(r2);    // 1/r
      y = _mm512_mul_ps(y, _mm512_fnmadd_ps(_mm512_mul_ps(half, r2), _mm512_mul_ps(y, y), three_halves));
      // r^2 - xi^2 = 2 xi.eta + eta.eta, over |xi| (r + |xi|), 1/(r + |xi|) refined once
      const __m512 grown = _mm512_fmadd_ps(
          hx, _mm512_fmadd_ps(two, ex, hx),
          _mm512_fmadd_ps(hy, _mm512_fmadd_ps(two, ey, hy), _mm512_mul_ps(hz, _mm512_fmadd_ps(two, ez, hz))));
      const __m512 sum = _mm512_add_ps(_mm512_mul_ps(r2, y), _mm512_set1_ps(o.ref_length));
      __m512 inv_sum = _mm512_rcp14_ps(sum);
      inv_sum = _mm512_mul_ps(inv_sum, _mm512_fnmadd_ps(sum, inv_sum, two));
      const __m512 s = _mm512_mul_ps(_mm512_mul_ps(grown, _mm512_set1_ps(1.0f / o.ref_length)), inv_sum);
      const __m128i bytes = _mm_maskz_loadu_epi8(in_row, slot);
      const __mmask16 was = _mm_test_epi8_mask(bytes, bytes);
      __m512 limit = _mm512_set1_ps(static_cast<float>(o.crit_stretch));
      if (ALPHA) {
        const __m512 raise = _mm512_mask_mul_ps(no_raise, was, _mm512_set1_ps(static_cast<float>(-o.alpha)), s);
        ra = _mm512_max_ps(ra, raise);
        _mm512_storeu_ps(p.raise_next + b, _mm512_max_ps(_mm512_loadu_ps(p.raise_next + b), raise));
        limit = _mm512_add_ps(limit, _mm512_min_ps(raise_i, _mm512_loadu_ps(p.raise + b)));
      }
      const __mmask16 live = was & static_cast<__mmask16>(~_mm512_cmp_ps_mask(s, limit, _CMP_GT_OQ));
      if (live != was) {
        _mm_mask_storeu_epi8(slot, in_row, _mm_maskz_mov_epi8(live, _mm_set1_epi8(1)));
        report_over_limit(over_limit, first_report, r, q);
      }
      const __m512 fr = _mm512_mul_ps(_mm512_set1_ps(static_cast<float>(o.stiffness_length * o.inv_ref_length)),
                                      _mm512_mul_ps(s, y));
      if (WITH_ENERGY) {
        const __m512 s_live = _mm512_maskz_mov_ps(live, s), s2 = _mm512_mul_ps(s_live, s_live);
        const __m512d k = _mm512_set1_pd(0.5 * o.stiffness_length);
        energy = _mm512_fmadd_pd(_mm512_cvtps_pd(_mm512_castps512_ps256(s2)), k, energy);
        energy = _mm512_fmadd_pd(_mm512_cvtps_pd(_mm512_extractf32x8_ps(s2, 1)), k, energy);
      }
      ax = _mm512_mask3_fmadd_ps(fr, dx, ax, live);
      ay = _mm512_mask3_fmadd_ps(fr, dy, ay, live);
      az = _mm512_mask3_fmadd_ps(fr, dz, az, live);
      _mm512_storeu_ps(p.fx + b, _mm512_mask3_fnmadd_ps(fr, dx, _mm512_loadu_ps(p.fx + b), live));
      _mm512_storeu_ps(p.fy + b, _mm512_mask3_fnmadd_ps(fr, dy, _mm512_loadu_ps(p.fy + b), live));
      _mm512_storeu_ps(p.fz + b, _mm512_mask3_fnmadd_ps(fr, dz, _mm512_loadu_ps(p.fz + b), live));
    }
    _mm512_storeu_ps(p.fx + a, _mm512_add_ps(_mm512_loadu_ps(p.fx + a), ax));
    _mm512_storeu_ps(p.fy + a, _mm512_add_ps(_mm512_loadu_ps(p.fy + a), ay));
    _mm512_storeu_ps(p.fz + a, _mm512_add_ps(_mm512_loadu_ps(p.fz + a), az));
    if (ALPHA) _mm512_storeu_ps(p.raise_next + a, _mm512_max_ps(_mm512_loadu_ps(p.raise_next + a), ra));
  }
  return WITH_ENERGY ? _mm512_reduce_add_pd(energy) : 0.0;
}

// The row sweep signature of the other instruction sets (the AVX-512 loops keep no sums in `own`).
template <class Real, bool WITH_ENERGY, bool ALPHA> double sweep_row_avx512(PDEM_ROW_ARGS(Real))
{
  if constexpr (std::is_same_v<Real, double>)
    return sweep_row_avx512_double<WITH_ENERGY, ALPHA>(bonds, r, p, flags, over_limit);
  else
    return sweep_row_avx512_mixed<WITH_ENERGY, ALPHA>(bonds, r, p, flags, over_limit);
}
#pragma GCC diagnostic pop
#undef PDEM_AVX512

bool cpu_has(RowIsa isa)
{
  __builtin_cpu_init();    // in case this runs before libgcc's own initialiser
  switch (isa) {
    case RowIsa::portable: return true;
    case RowIsa::avx2: return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    case RowIsa::avx512:
      return cpu_has(RowIsa::avx2) && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
          __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl");
  }
  return false;
}
#else
bool cpu_has(RowIsa isa) { return isa == RowIsa::portable; }
#endif
#undef PDEM_ROW_ARGS

// The (energy, alpha) instance of a row sweep for this instruction set.
template <class Real> RowSweep<Real> pick_row_sweep(RowIsa isa, bool with_energy, bool alpha)
{
#define PDEM_PICK(name)                                                                            \
  return alpha ? (with_energy ? &name<Real, true, true> : &name<Real, false, true>)                \
               : (with_energy ? &name<Real, true, false> : &name<Real, false, false>)
#ifdef PDEM_ROWS_X86
  if (isa == RowIsa::avx512) PDEM_PICK(sweep_row_avx512);
  if (isa == RowIsa::avx2) PDEM_PICK(sweep_row_avx2);
#endif
  PDEM_PICK(sweep_row_portable);
#undef PDEM_PICK
}

template <class Real>
double sweep_rows(RowBonds &bonds, const PointsOf<Real> &p, OverLimit &over_limit, bool with_energy, RowIsa isa)
{
  const auto sweep = pick_row_sweep<Real>(isa, with_energy, bonds.any_alpha);
  std::vector<Real> own;
  double energy = 0.0;
  for (int r = 0; r < static_cast<int>(bonds.rows.size()); r++) {
    const size_t need = 4 * static_cast<size_t>(bonds.rows[r].length) + row_padding;
    if (own.size() < need) own.resize(need);
    energy += sweep(bonds, r, p, bonds.intact.data(), own.data(), over_limit);
  }
  return energy;
}

}    // namespace

bool row_isa_available(RowIsa isa) { return cpu_has(isa); }

const char *row_isa_name(RowIsa isa)
{
  return isa == RowIsa::avx512 ? "avx512" : isa == RowIsa::avx2 ? "avx2" : "portable";
}

bool row_isa_named(const char *name, RowIsa &isa)
{
  for (RowIsa candidate : {RowIsa::portable, RowIsa::avx2, RowIsa::avx512})
    if (std::strcmp(name, row_isa_name(candidate)) == 0) {
      isa = candidate;
      return true;
    }
  return false;
}

RowIsa best_row_isa()
{
  static const RowIsa best = [] {
    RowIsa cap = RowIsa::avx512;
    if (const char *asked = std::getenv("PDEM_ROWS_ISA")) row_isa_named(asked, cap);    // else ignored (pair_style warns)
    for (RowIsa isa : {RowIsa::avx512, RowIsa::avx2})
      if (isa <= cap && cpu_has(isa)) return isa;
    return RowIsa::portable;
  }();
  return best;
}

double row_bond_forces(RowBonds &bonds, const RowPoints &p, OverLimit &over_limit, bool with_energy, RowIsa isa)
{
  return sweep_rows<double>(bonds, p, over_limit, with_energy, isa);
}

double row_bond_forces(RowBonds &bonds, const RowPointsMixed &p, OverLimit &over_limit, bool with_energy, RowIsa isa)
{
  return sweep_rows<float>(bonds, p, over_limit, with_energy, isa);
}

}    // namespace PDEM
