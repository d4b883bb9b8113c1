// Restart records in the LAMMPS layout, written and read the same way by every style.
//   Fixes: rank 0 writes the record's size in bytes, then the values; Fix::restart(char *) gets
//   the values back on every rank.
//   Pair styles: Pair::write_restart(FILE *) on rank 0, Pair::read_restart(FILE *) with the file
//   open on rank 0 only. Each style's record starts with a layout tag, so that a file written with
//   another layout stops with an error that names it instead of reading shifted values.
#ifndef PDEM_GLOBAL_RESTART_H
#define PDEM_GLOBAL_RESTART_H

#include "comm.h"
#include "error.h"
#include "lammps.h"
#include "utils.h"

#include <array>
#include <cstdint>
#include <cstdio>

namespace PDEM {

inline void write_global_restart(int rank, FILE *fp, const double *values, int n)
{
  if (rank != 0) return;
  const int size = n * static_cast<int>(sizeof(double));
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(values, sizeof(double), n, fp);
}

// n values read on rank 0 and given to every rank.
template <class T> void read_on_rank0_and_share(LAMMPS_NS::LAMMPS *lmp, FILE *fp, T *values, int n)
{
  if (lmp->comm->me == 0) LAMMPS_NS::utils::sfread(FLERR, values, sizeof(T), n, fp, nullptr, lmp->error);
  MPI_Bcast(values, static_cast<int>(n * sizeof(T)), MPI_BYTE, 0, lmp->world);
}

// LAMMPS's layout of per-type-pair coefficients: for each type pair I <= J its setflag and, when
// set, N values. get(i, j) gives them as std::array<double, N>; put(i, j, values) takes them back.
template <int N, class Get> void write_type_pairs(FILE *fp, int ntypes, int **setflag, Get get)
{
  for (int i = 1; i <= ntypes; i++)
    for (int j = i; j <= ntypes; j++) {
      fwrite(&setflag[i][j], sizeof(int), 1, fp);
      if (!setflag[i][j]) continue;
      const auto values = get(i, j);
      static_assert(values.size() == N, "write_type_pairs: get() gives N values");
      fwrite(values.data(), sizeof(double), N, fp);
    }
}
template <int N, class Put>
void read_type_pairs(LAMMPS_NS::LAMMPS *lmp, FILE *fp, int ntypes, int **setflag, Put put)
{
  for (int i = 1; i <= ntypes; i++)
    for (int j = i; j <= ntypes; j++) {
      read_on_rank0_and_share(lmp, fp, &setflag[i][j], 1);
      if (!setflag[i][j]) continue;
      double values[N];
      read_on_rank0_and_share(lmp, fp, values, N);
      put(i, j, values);
    }
}

// A pair style's layout tag: "PD", a style number and the layout's version, one byte each.
constexpr std::int32_t restart_layout_tag(int style, int version)
{
  return (0x50 << 24) | (0x44 << 16) | (style << 8) | version;
}

inline void write_restart_layout(FILE *fp, std::int32_t tag) { fwrite(&tag, sizeof(tag), 1, fp); }

// Collective. Files written before the styles carried a tag begin with other data: they fail too.
inline void read_restart_layout(LAMMPS_NS::LAMMPS *lmp, FILE *fp, std::int32_t expected, const char *style)
{
  std::int32_t found = 0;
  read_on_rank0_and_share(lmp, fp, &found, 1);
  if (found != expected)
    lmp->error->all(FLERR, "pair {}: the restart file holds this style's settings in layout {:#x}, but this plugin "
                           "reads layout {:#x} (a file written by another version of the plugin, or before layouts "
                           "were tagged): continue it with the plugin that wrote it, or start the run from its deck",
                    style, static_cast<std::uint32_t>(found), static_cast<std::uint32_t>(expected));
}

}    // namespace PDEM

#endif
