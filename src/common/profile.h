// The plugin's own section timers, for tools/pdem_profile.py (doc/performance.md, section 7).
//
// Off unless the environment variable PDEM_PROFILE is set to a value other than 0 when the
// plugin is loaded: then each timed section costs two MPI_Wtime() calls, otherwise one test of a
// cached flag. The totals are printed, per section as min / avg / max over the ranks, by the
// storage fixes at the end of each run (report()), and reset for the next run.
#ifndef PDEM_COMMON_PROFILE_H
#define PDEM_COMMON_PROFILE_H

#include "lammps.h"
#include "utils.h"

#include <mpi.h>

#include <cstdlib>
#include <cstring>

namespace PDEM {
namespace profile {

  enum Section {
    pmb_rows,             // pdem/pmb: bonds in lattice rows
    pmb_list,             // pdem/pmb: the general bond-list loop (bonds outside rows, per-atom tallies)
    pmb_relist,           // pdem/pmb: bond list and row compile after atoms migrated or were sorted
    pmb_ghosts,           // pdem/pmb: ghost partners re-resolved after a re-neighbouring
    contact_pairs,        // pdem/hertz/mindlin: the contact loop
    contact_candidates,   // pdem/hertz/mindlin: candidate list (neighbor list less bonded pairs)
    adapt,                // fix pdem/adapt: the stable and contact time-step limits
    damage,               // compute pdem/damage/atom
    output,               // fix pdem/damage: HDF5 snapshots (their damage compute included)
    nsections
  };

  inline const char *name(int s)
  {
    static const char *const names[nsections] = {
        "pmb rows", "pmb list", "pmb relist", "pmb ghosts", "contact pairs",
        "contact candidates", "adapt dt", "damage compute", "hdf5 output"};
    return names[s];
  }

  inline bool enabled()
  {
    static const bool on = [] {
      const char *v = std::getenv("PDEM_PROFILE");
      return v && *v && std::strcmp(v, "0") != 0;
    }();
    return on;
  }

  struct Totals {
    double seconds[nsections] = {};
    long calls[nsections] = {};
  };
  inline Totals &totals()
  {
    static Totals t;
    return t;
  }

  // Adds the time from construction to destruction to one section.
  class Scope {
   public:
    explicit Scope(Section s) : section(s), start(enabled() ? MPI_Wtime() : -1.0) {}
    ~Scope()
    {
      if (start >= 0.0) {
        totals().seconds[section] += MPI_Wtime() - start;
        totals().calls[section]++;
      }
    }
    Scope(const Scope &) = delete;
    Scope &operator=(const Scope &) = delete;

   private:
    Section section;
    double start;
  };

  // Collective. Prints the sections that ran on any rank (seconds min / avg / max over the ranks,
  // calls on rank 0) under a header tools/pdem_profile.py finds, then resets the totals. Prints
  // nothing when no section ran (the second of two storage fixes to report at one run's end).
  inline void report(LAMMPS_NS::LAMMPS *lmp, MPI_Comm world)
  {
    if (!enabled()) return;
    int me = 0, nprocs = 1;
    MPI_Comm_rank(world, &me);
    MPI_Comm_size(world, &nprocs);
    Totals &t = totals();
    double lo[nsections], hi[nsections], sum[nsections];
    MPI_Allreduce(t.seconds, lo, nsections, MPI_DOUBLE, MPI_MIN, world);
    MPI_Allreduce(t.seconds, hi, nsections, MPI_DOUBLE, MPI_MAX, world);
    MPI_Allreduce(t.seconds, sum, nsections, MPI_DOUBLE, MPI_SUM, world);
    long calls[nsections];
    MPI_Allreduce(t.calls, calls, nsections, MPI_LONG, MPI_MAX, world);
    t = Totals();
    bool any = false;
    for (int s = 0; s < nsections; s++) any |= calls[s] > 0;
    if (!any || me != 0) return;
    std::string text = "PDEM profile (seconds over ranks; PDEM_PROFILE):\n"
                       "  section            |   min time |   avg time |   max time |    calls\n";
    for (int s = 0; s < nsections; s++)
      if (calls[s] > 0)
        text += fmt::format("  {:<18} | {:10.4f} | {:10.4f} | {:10.4f} | {:8d}\n", name(s), lo[s], sum[s] / nprocs,
                            hi[s], calls[s]);
    LAMMPS_NS::utils::logmesg(lmp, text);
  }

}    // namespace profile
}    // namespace PDEM

#endif
