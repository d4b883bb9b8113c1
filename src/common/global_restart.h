// A fix's global restart record in the LAMMPS layout: rank 0 writes its size in bytes, then the
// values; Fix::restart(char *) gets the values back on every rank.
#ifndef PDEM_GLOBAL_RESTART_H
#define PDEM_GLOBAL_RESTART_H

#include <cstdio>

namespace PDEM {

inline void write_global_restart(int rank, FILE *fp, const double *values, int n)
{
  if (rank != 0) return;
  const int size = n * static_cast<int>(sizeof(double));
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(values, sizeof(double), n, fp);
}

}    // namespace PDEM

#endif
