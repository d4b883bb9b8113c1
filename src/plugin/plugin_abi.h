// Declarations of the LAMMPS plugin loader's C interface.
//
// The stock wheel does not install lammpsplugin.h, so PDEM states the interface itself.
// The layout must match what LAMMPS's `plugin load` expects (documented in the LAMMPS
// Developer guide, "Writing plugins"): the loader calls lammpsplugin_init(lmp, handle, regfunc)
// and the plugin calls regfunc once per style it provides.
#ifndef PDEM_PLUGIN_ABI_H
#define PDEM_PLUGIN_ABI_H

extern "C" {
using pdem_creator_lmp = void *(void *);                // pair, bond, command ...: (LAMMPS *)
using pdem_creator_args = void *(void *, int, char **);  // fix, compute, region: (LAMMPS *, narg, arg)

struct lammpsplugin_t {
  const char *version;    // LAMMPS version string the plugin was built for
  const char *style;      // "pair", "fix", "compute", ...
  const char *name;       // style name as used in an input deck
  const char *info;       // one line shown by `plugin list`
  const char *author;
  union {
    pdem_creator_lmp *v1;
    pdem_creator_args *v2;
  } creator;
  void *handle;           // dlopen handle, passed through from the loader
};

using lammpsplugin_regfunc = void (*)(lammpsplugin_t *, void *);
void lammpsplugin_init(void *lmp, void *handle, void *regfunc);

// From the LAMMPS C library interface (library.h): stable across versions, unlike class layouts.
int lammps_version(void *handle);
}

#endif
