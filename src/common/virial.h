// Virial tallies in LAMMPS's component order (xx, yy, zz, xy, xz, yz).
#ifndef PDEM_COMMON_VIRIAL_H
#define PDEM_COMMON_VIRIAL_H

namespace PDEM {

// v += scale a (x) b, the six components LAMMPS keeps.
inline void add_outer_product(double v[6], const double *a, const double *b, double scale = 1.0)
{
  v[0] += scale * a[0] * b[0], v[1] += scale * a[1] * b[1], v[2] += scale * a[2] * b[2];
  v[3] += scale * a[0] * b[1], v[4] += scale * a[0] * b[2], v[5] += scale * a[1] * b[2];
}

}    // namespace PDEM

#endif
