// Lattice rows of PMB bonds: the bond loop for points created on a lattice, without LAMMPS.
//
// Points are numbered in atom-ID order (the order create_atoms makes them: along lattice rows).
// A row is a run of consecutive points whose bonds to later points have the same index offsets and
// the same constants (interior points of a lattice row, for one material; a point that lacks a
// bond at one of its row's offsets has a hole there: a slot whose intact flag is 0); its bonds are
// evaluated one offset at a time over the whole row, on coordinates kept in separate contiguous
// arrays, so that partners are contiguous too and the compiler vectorises the loop. Bonds that do
// not fit a row (points in no row, partners on other ranks) stay in the general list.
// The physics of one bond is that of laws/pmb.h: f = k/xi s / r along the bond, w = 1/2 k s^2.
#ifndef PDEM_PD_PMB_ROWS_H
#define PDEM_PD_PMB_ROWS_H

#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

namespace PDEM {

struct RowOffset {
  int offset;                  // partner = point + offset (> 0), in row numbering
  double stiffness_length;     // c beta V_i V_j xi (as ListedBond)
  double inv_ref_length;       // 1/xi
  double crit_stretch;         // s0: the bond breaks when s > s0 + the raise (the test of the general loop)
  double alpha;                // compression raise of the critical stretch (0: none)
  float ref[3] = {0, 0, 0};    // mixed precision: the reference bond X_partner - X_point, the same along the row
  float ref_length = 0;        // mixed precision: |ref| (single precision)
  void set_reference(const double bond[3])
  {
    for (int d = 0; d < 3; d++) ref[d] = static_cast<float>(bond[d]);
    ref_length = std::sqrt(ref[0] * ref[0] + ref[1] * ref[1] + ref[2] * ref[2]);
  }
};

struct Row {
  int start, length;           // points start .. start + length - 1
  int first_offset, noffsets;  // into the offsets table
  long first_bond;             // this row's intact flags: first_bond + o * length + t (holes too)
};

struct RowBonds {
  std::vector<Row> rows;
  std::vector<RowOffset> offsets;
  // Per row slot: 1 for a bond until it breaks, then 0; 0 for a hole. One byte, for either
  // precision: the sweep reads the flags every step, and doubles would multiply that traffic by 8.
  std::vector<std::uint8_t> intact;
  long nbonds = 0;               // slots that held a bond when the rows were compiled
  bool any_alpha = false;        // some offset has alpha > 0: the sweep keeps the raises
  long size() const { return static_cast<long>(intact.size()); }    // while compiling
  bool slot_intact(long k) const { return intact[k] != 0; }
  void clear_slot(long k) { intact[k] = 0; }
};

// Every per-point array below must extend row_padding elements past the last point (any values):
// the AVX-512 loop works on whole vectors and reads, and writes back unchanged, the elements past
// a row's end.
constexpr int row_padding = 16;
static_assert(row_padding >= 15, "the AVX-512 loop reads up to 15 floats past a row's last point");

// Per-point arrays in row numbering.
struct RowPoints {
  const double *x, *y, *z;
  double *fx, *fy, *fz;           // forces are added
  const double *raise = nullptr;  // alpha: each point's critical-stretch raise from the last step
  double *raise_next = nullptr;   // alpha: raised to max(-alpha s) over the point's intact row bonds
};

// The same in mixed precision (pair_style keyword `precision mixed`): each point's displacement
// u = x - X from a reference position X whose differences along a row are the offsets' `ref`,
// in single precision, forces in single precision. The stretch is computed without cancellation,
// s = (2 xi.eta + eta.eta) / (|xi| (|xi + eta| + |xi|)) with eta = u_partner - u_point, so its
// error is relative to the deformation (about 1e-7 of s) and to |u| (about 6e-8 |u| / |xi|), not
// 1e-7 of the bond's length as x_partner - x_point in single precision would give.
struct RowPointsMixed {
  const float *x, *y, *z;    // displacements u
  float *fx, *fy, *fz;
  const float *raise = nullptr;
  float *raise_next = nullptr;
};

// The row loop's instruction sets, from the portable x86-64 (or other) build up. The best one the
// CPU has is used, at most the one named by the environment variable PDEM_ROWS_ISA (portable,
// avx2 or avx512: same-machine A/B timing, comparisons against the portable loop).
//   avx2    AVX2 + FMA: the portable loop's arithmetic, 4 doubles (8 floats) per instruction
//   avx512  AVX-512 F/DQ/BW/VL: 8 doubles (16 floats); 1/r from the reciprocal-square-root
//           estimate and Newton steps instead of a square root and a division (within 2 ulp of
//           the correctly rounded r: the forces differ from the other loops in the last bits)
enum class RowIsa { portable, avx2, avx512 };
RowIsa best_row_isa();                   // what the CPU has, capped by PDEM_ROWS_ISA
bool row_isa_available(RowIsa isa);      // the CPU has it (and this build has its loop)
const char *row_isa_name(RowIsa isa);
bool row_isa_named(const char *name, RowIsa &isa);    // isa from its name; false (isa kept) if none

// Forces of every intact row bond: adds to p.fx, p.fy, p.fz (both ends) and returns the sum of
// 1/2 k s^2 over them (0 unless with_energy). A bond stretched past s0 + min(raise_i, raise_j)
// gets no force and its intact flag becomes 0 here; the (row, offset index) pairs where that
// happened are reported in `over_limit` for the caller to break the bonds in its own storage.
// `isa` must be available.
double row_bond_forces(RowBonds &bonds, const RowPoints &p, std::vector<std::pair<int, int>> &over_limit,
                       bool with_energy, RowIsa isa = best_row_isa());
double row_bond_forces(RowBonds &bonds, const RowPointsMixed &p, std::vector<std::pair<int, int>> &over_limit,
                       bool with_energy, RowIsa isa = best_row_isa());

}    // namespace PDEM

#endif
