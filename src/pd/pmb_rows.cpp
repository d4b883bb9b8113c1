#include "pd/pmb_rows.h"

#include "laws/pmb.h"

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
// WITH_ENERGY: most steps need no energy, and its tally costs a few percent); `lost` counts bonds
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
      s = laws::stretch_from_growth(grown, inv, rr, len);
    } else {
      dx = xj[t] - xi[t], dy = yj[t] - yi[t], dz = zj[t] - zi[t];
      rr = std::sqrt(dx * dx + dy * dy + dz * dz);
      s = laws::stretch_from_inverse(rr, inv);
    }
    const Real was = intact[t];
    Real limit = s0;
    if (ALPHA) {
      // As the general loop: the raise counts the bond's stretch if it was intact, even if it breaks now.
      // Value selects, not std::max/min: those return references, which GCC does not vectorise.
      const Real raise = was > 0 ? laws::compression_raise(alpha, s) : -std::numeric_limits<Real>::infinity();
      const Real own = ra[t], partner = raise_next_j[t], ri = raise_i[t], rj = raise_j[t];
      ra[t] = own > raise ? own : raise;
      raise_next_j[t] = partner > raise ? partner : raise;
      limit = laws::raised_limit(s0, ri, rj);
    }
    const Real live = laws::bond_breaks(s, limit) ? 0 : was;
    intact[t] = live;
    lost += was - live;
    // A hole's partner is any point, possibly (fragments) at the same place: rr may be 0, and the
    // zero numerator over a positive floor keeps its force 0 (the floor changes no real bond).
    const Real fr = live * laws::bond_force_per_length(k_over_xi, s, rr > r_floor ? rr : r_floor);
    if (WITH_ENERGY) sum_s2 += live * (s * s);    // laws::bond_energy with the offset's k xi factored out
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
// The same loop for CPUs with AVX2 and FMA; FMA is what pays most (doc/performance.md, sections 6
// and 11). This file is built with -ffp-contract=fast: each bond's
// force is used once, with opposite signs at its two ends, so the contracted arithmetic keeps
// momentum to round-off (bonds evaluated from both sides, to ghosts, stay in the general list,
// which is built without contraction).
template <class Real, bool WITH_ENERGY, bool ALPHA>
__attribute__((target("avx2,fma"))) double sweep_row_avx2(PDEM_ROW_ARGS(Real))
{
  return sweep_row<Real, WITH_ENERGY, ALPHA>(bonds, r, p, flags, own, over_limit);
}

// AVX-512: the same bond law on whole vectors (8 doubles or 16 floats), the flags as bit masks,
// with three changes that each paid on a Sapphire Rapids core (doc/performance.md section 11):
// - 1/r from the 14-bit reciprocal-square-root estimate refined by Newton steps (two in double,
//   one in float), and the mixed stretch's 1/(r + |xi|) likewise from the reciprocal estimate:
//   the square root and the divisions share one divider unit, which bounded the loop;
// - one vector of the row's points at a time through all the row's offsets: their positions and
//   raises, and their force and raise sums, stay in registers, so that a bond costs the loads and
//   stores of its partners' values only (an offset-by-offset order reloaded them);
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

// The AVX-512 operations the loop below needs, for double (8 lanes) and float (16 lanes).
#define PDEM_V512 __attribute__((target(PDEM_AVX512), always_inline)) static inline
template <class Real> struct V512;
template <> struct V512<double> {
  using Vec = __m512d;
  using Mask = __mmask8;
  static constexpr int width = 8;
  PDEM_V512 Vec set1(double v) { return _mm512_set1_pd(v); }
  PDEM_V512 Vec load(const double *at) { return _mm512_loadu_pd(at); }
  PDEM_V512 void store(double *at, Vec v) { _mm512_storeu_pd(at, v); }
  PDEM_V512 Vec add(Vec a, Vec b) { return _mm512_add_pd(a, b); }
  PDEM_V512 Vec sub(Vec a, Vec b) { return _mm512_sub_pd(a, b); }
  PDEM_V512 Vec mul(Vec a, Vec b) { return _mm512_mul_pd(a, b); }
  PDEM_V512 Vec fmadd(Vec a, Vec b, Vec c) { return _mm512_fmadd_pd(a, b, c); }
  PDEM_V512 Vec fnmadd(Vec a, Vec b, Vec c) { return _mm512_fnmadd_pd(a, b, c); }
  PDEM_V512 Vec fmsub(Vec a, Vec b, Vec c) { return _mm512_fmsub_pd(a, b, c); }
  PDEM_V512 Vec max(Vec a, Vec b) { return _mm512_max_pd(a, b); }    // b where either is NaN
  PDEM_V512 Vec min(Vec a, Vec b) { return _mm512_min_pd(a, b); }
  PDEM_V512 Mask greater(Vec a, Vec b) { return _mm512_cmp_pd_mask(a, b, _CMP_GT_OQ); }
  PDEM_V512 Vec mask_mul(Vec otherwise, Mask m, Vec a, Vec b) { return _mm512_mask_mul_pd(otherwise, m, a, b); }
  PDEM_V512 Vec zero_unless(Mask m, Vec a) { return _mm512_maskz_mov_pd(m, a); }
  // c + a b, c - a b in the lanes of m; c elsewhere.
  PDEM_V512 Vec fmadd_in(Mask m, Vec a, Vec b, Vec c) { return _mm512_mask3_fmadd_pd(a, b, c, m); }
  PDEM_V512 Vec fnmadd_in(Mask m, Vec a, Vec b, Vec c) { return _mm512_mask3_fnmadd_pd(a, b, c, m); }
  // 1/sqrt(r2): the 14-bit estimate and two Newton steps.
  PDEM_V512 Vec inv_sqrt(Vec r2)
  {
    const Vec h = mul(set1(0.5), r2);
    Vec y = _mm512_rsqrt14_pd(r2);
    y = mul(y, fnmadd(h, mul(y, y), set1(1.5)));
    return mul(y, fnmadd(h, mul(y, y), set1(1.5)));
  }
  PDEM_V512 __m512d add_to(__m512d sum, Vec v, double k) { return _mm512_fmadd_pd(v, _mm512_set1_pd(k), sum); }
};
template <> struct V512<float> {
  using Vec = __m512;
  using Mask = __mmask16;
  static constexpr int width = 16;
  PDEM_V512 Vec set1(float v) { return _mm512_set1_ps(v); }
  PDEM_V512 Vec load(const float *at) { return _mm512_loadu_ps(at); }
  PDEM_V512 void store(float *at, Vec v) { _mm512_storeu_ps(at, v); }
  PDEM_V512 Vec add(Vec a, Vec b) { return _mm512_add_ps(a, b); }
  PDEM_V512 Vec sub(Vec a, Vec b) { return _mm512_sub_ps(a, b); }
  PDEM_V512 Vec mul(Vec a, Vec b) { return _mm512_mul_ps(a, b); }
  PDEM_V512 Vec fmadd(Vec a, Vec b, Vec c) { return _mm512_fmadd_ps(a, b, c); }
  PDEM_V512 Vec fnmadd(Vec a, Vec b, Vec c) { return _mm512_fnmadd_ps(a, b, c); }
  PDEM_V512 Vec max(Vec a, Vec b) { return _mm512_max_ps(a, b); }
  PDEM_V512 Vec min(Vec a, Vec b) { return _mm512_min_ps(a, b); }
  PDEM_V512 Mask greater(Vec a, Vec b) { return _mm512_cmp_ps_mask(a, b, _CMP_GT_OQ); }
  PDEM_V512 Vec mask_mul(Vec otherwise, Mask m, Vec a, Vec b) { return _mm512_mask_mul_ps(otherwise, m, a, b); }
  PDEM_V512 Vec zero_unless(Mask m, Vec a) { return _mm512_maskz_mov_ps(m, a); }
  PDEM_V512 Vec fmadd_in(Mask m, Vec a, Vec b, Vec c) { return _mm512_mask3_fmadd_ps(a, b, c, m); }
  PDEM_V512 Vec fnmadd_in(Mask m, Vec a, Vec b, Vec c) { return _mm512_mask3_fnmadd_ps(a, b, c, m); }
  // One Newton step: 14 bits to about float's 24.
  PDEM_V512 Vec inv_sqrt(Vec r2)
  {
    const Vec y = _mm512_rsqrt14_ps(r2);
    return mul(y, fnmadd(mul(set1(0.5f), r2), mul(y, y), set1(1.5f)));
  }
  PDEM_V512 Vec inv(Vec v)
  {
    const Vec q = _mm512_rcp14_ps(v);
    return mul(q, fnmadd(v, q, set1(2.0f)));
  }
  // The energy in double, as the other loops sum it.
  PDEM_V512 __m512d add_to(__m512d sum, Vec v, double k)
  {
    sum = _mm512_fmadd_pd(_mm512_cvtps_pd(_mm512_castps512_ps256(v)), _mm512_set1_pd(k), sum);
    return _mm512_fmadd_pd(_mm512_cvtps_pd(_mm512_extractf32x8_ps(v, 1)), _mm512_set1_pd(k), sum);
  }
};
#undef PDEM_V512

// One row, one vector of its points at a time, in either precision (mixed: u in place of x,
// s = (2 xi.eta + eta.eta) / (|xi| (|xi + eta| + |xi|)) as in sweep_offset).
template <class Real, bool WITH_ENERGY, bool ALPHA>
__attribute__((target(PDEM_AVX512))) double sweep_row_avx512(const RowBonds &bonds, int r, const PointsOf<Real> &p,
                                                              std::uint8_t *flags, Real *, OverLimit &over_limit)
{
  using V = V512<Real>;
  using Vec = typename V::Vec;
  using Mask = typename V::Mask;
  constexpr bool MIXED = std::is_same_v<Real, float>;
  constexpr int W = V::width;
  const Row &row = bonds.rows[r];
  const int n = row.length, i0 = row.start;
  const RowOffset *const offsets = bonds.offsets.data() + row.first_offset;
  const Vec zero = V::set1(Real(0)), r2_floor = V::set1(MIXED ? Real(1e-30) : Real(1e-200));
  const Vec no_raise = V::set1(-std::numeric_limits<Real>::infinity());
  const size_t first_report = over_limit.size();
  __m512d energy = _mm512_setzero_pd();
  for (int t = 0; t < n; t += W) {
    const Mask in_row = n - t >= W ? Mask(~0u) : Mask((1u << (n - t)) - 1);
    const int a = i0 + t;
    const Vec xi = V::load(p.x + a), yi = V::load(p.y + a), zi = V::load(p.z + a);
    const Vec raise_i = ALPHA ? V::load(p.raise + a) : zero;
    Vec ax = zero, ay = zero, az = zero, ra = no_raise;
    for (int q = 0; q < row.noffsets; q++) {
      const RowOffset &o = offsets[q];
      const int b = a + o.offset;
      std::uint8_t *const slot = flags + row.first_bond + static_cast<long>(q) * n + t;
      const Vec hx = V::sub(V::load(p.x + b), xi), hy = V::sub(V::load(p.y + b), yi), hz = V::sub(V::load(p.z + b), zi);
      Vec dx = hx, dy = hy, dz = hz, ex = zero, ey = zero, ez = zero;
      if constexpr (MIXED) {
        ex = V::set1(o.ref[0]), ey = V::set1(o.ref[1]), ez = V::set1(o.ref[2]);
        dx = V::add(ex, hx), dy = V::add(ey, hy), dz = V::add(ez, hz);
      }
      const Vec r2 = V::max(r2_floor, V::fmadd(dx, dx, V::fmadd(dy, dy, V::mul(dz, dz))));
      const Vec y = V::inv_sqrt(r2);    // 1/r
      Vec s;
      if constexpr (MIXED) {
        // r^2 - xi^2 = 2 xi.eta + eta.eta, over |xi| (r + |xi|)
        const Vec two = V::set1(2.0f);
        const Vec grown = V::fmadd(hx, V::fmadd(two, ex, hx),
                                   V::fmadd(hy, V::fmadd(two, ey, hy), V::mul(hz, V::fmadd(two, ez, hz))));
        const Vec sum = V::add(V::mul(r2, y), V::set1(o.ref_length));
        s = V::mul(V::mul(grown, V::set1(1.0f / o.ref_length)), V::inv(sum));
      } else {
        s = V::fmsub(V::mul(r2, y), V::set1(o.inv_ref_length), V::set1(1.0));
      }
      const __m128i bytes = _mm_maskz_loadu_epi8(in_row, slot);
      const Mask was = static_cast<Mask>(_mm_test_epi8_mask(bytes, bytes));
      Vec limit = V::set1(static_cast<Real>(o.crit_stretch));
      if (ALPHA) {
        const Vec raise = V::mask_mul(no_raise, was, V::set1(static_cast<Real>(-o.alpha)), s);
        ra = V::max(ra, raise);
        V::store(p.raise_next + b, V::max(V::load(p.raise_next + b), raise));
        limit = V::add(limit, V::min(raise_i, V::load(p.raise + b)));
      }
      const Mask live = was & static_cast<Mask>(~V::greater(s, limit));
      if (live != was) {
        _mm_mask_storeu_epi8(slot, in_row, _mm_maskz_mov_epi8(live, _mm_set1_epi8(1)));
        report_over_limit(over_limit, first_report, r, q);
      }
      // (k/xi) s / r per unit of the bond vector, summed for intact bonds (`live`) only.
      const Vec fr = V::mul(V::set1(static_cast<Real>(o.stiffness_length * o.inv_ref_length)), V::mul(s, y));
      if (WITH_ENERGY) {
        const Vec s_live = V::zero_unless(live, s);
        energy = V::add_to(energy, V::mul(s_live, s_live), 0.5 * o.stiffness_length);
      }
      ax = V::fmadd_in(live, fr, dx, ax);
      ay = V::fmadd_in(live, fr, dy, ay);
      az = V::fmadd_in(live, fr, dz, az);
      V::store(p.fx + b, V::fnmadd_in(live, fr, dx, V::load(p.fx + b)));
      V::store(p.fy + b, V::fnmadd_in(live, fr, dy, V::load(p.fy + b)));
      V::store(p.fz + b, V::fnmadd_in(live, fr, dz, V::load(p.fz + b)));
    }
    V::store(p.fx + a, V::add(V::load(p.fx + a), ax));
    V::store(p.fy + a, V::add(V::load(p.fy + a), ay));
    V::store(p.fz + a, V::add(V::load(p.fz + a), az));
    if (ALPHA) V::store(p.raise_next + a, V::max(V::load(p.raise_next + a), ra));
  }
  return WITH_ENERGY ? _mm512_reduce_add_pd(energy) : 0.0;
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
  std::vector<Real> own;    // the row points' sums of the portable and AVX2 loops (AVX-512 keeps them in registers)
  const bool needs_own = isa != RowIsa::avx512;
  double energy = 0.0;
  for (int r = 0; r < static_cast<int>(bonds.rows.size()); r++) {
    const size_t need = 4 * static_cast<size_t>(bonds.rows[r].length) + row_padding;
    if (needs_own && own.size() < need) own.resize(need);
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
    // An unknown name leaves the cap (pair_style pdem/pmb warns of it).
    if (const char *asked = std::getenv("PDEM_ROWS_ISA")) row_isa_named(asked, cap);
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
