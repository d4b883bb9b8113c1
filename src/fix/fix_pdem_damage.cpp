#include "fix/fix_pdem_damage.h"
#include "common/profile.h"

#include "common/parse.h"
#include "pd/fix_pdem_bonds.h"

#include "atom.h"
#include "comm.h"
#include "compute.h"
#include "domain.h"
#include "error.h"
#include "group.h"
#include "input.h"
#include "memory.h"
#include "modify.h"
#include "update.h"
#include "variable.h"

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <regex>
#include <sys/stat.h>
#include <type_traits>

using namespace LAMMPS_NS;
using namespace FixConst;

namespace PDEM {

namespace {

// HDF5 prints its own error stack to stderr when a call fails. Opening or creating the file is the
// failure a user meets (a wrong path, a directory of that name), and the fix reports it itself,
// naming the file: the stack is silenced around those calls only (and restored after: other HDF5
// users in the process keep theirs; a failed write later still prints HDF5's diagnosis).
class QuietHdf5 {
 public:
  QuietHdf5()
  {
    H5Eget_auto2(H5E_DEFAULT, &handler, &data);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, handler, data); }
  QuietHdf5(const QuietHdf5 &) = delete;
  QuietHdf5 &operator=(const QuietHdf5 &) = delete;

 private:
  H5E_auto2_t handler = nullptr;
  void *data = nullptr;
};

hid_t open_file(const std::string &path, unsigned flags)
{
  const QuietHdf5 quiet;
  return H5Fopen(path.c_str(), flags, H5P_DEFAULT);
}

hid_t create_file(const std::string &path)
{
  const QuietHdf5 quiet;
  return H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
}

bool file_exists(const std::string &path)
{
  struct stat info;
  return stat(path.c_str(), &info) == 0;
}

std::string group_name(bigint step) { return fmt::format("step_{:012d}", step); }

// Per-point record layout in the gather buffer.
constexpr int base_values = 1 + 1 + 3 + 3 + 3 + 3 + 1 + 1 + 1;    // id, type, x0, x, u, v, damage, mass, volume

// Writes an n x cols dataset of doubles or 64-bit integers (one-dimensional when cols is 1, unless
// two_d), chunked and, at a deflate level above 0, compressed; integers byte-shuffled first, which
// lets deflate take the runs of zero high bytes (HDF5 needs a non-empty chunk, so an empty snapshot
// is written contiguous).
template <class T>
void write_dataset(hid_t group, const char *name, const std::vector<T> &data, hsize_t cols, int deflate_level,
                   bool two_d = false)
{
  const hid_t type = std::is_same<T, double>::value ? H5T_NATIVE_DOUBLE : H5T_NATIVE_LLONG;
  const hsize_t n = data.size() / cols;
  const hsize_t dims[2] = {n, cols};
  const int rank = (cols > 1 || two_d) ? 2 : 1;
  hid_t space = H5Screate_simple(rank, dims, nullptr);
  hid_t props = H5Pcreate(H5P_DATASET_CREATE);
  if (n > 0) {
    const hsize_t chunk[2] = {std::min<hsize_t>(n, 65536), cols};
    H5Pset_chunk(props, rank, chunk);
    if (deflate_level > 0) {
      if (!std::is_same<T, double>::value) H5Pset_shuffle(props);
      H5Pset_deflate(props, static_cast<unsigned>(deflate_level));
    }
  }
  hid_t set = H5Dcreate2(group, name, type, space, H5P_DEFAULT, props, H5P_DEFAULT);
  if (n > 0) H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data());
  H5Dclose(set);
  H5Pclose(props);
  H5Sclose(space);
}

bool is_keyword(const std::string &word)
{
  return word == "threshold" || word == "fields" || word == "globals" || word == "last" || word == "compress";
}

template <class T> void write_attribute(hid_t group, const char *name, hid_t type, T value)
{
  hid_t space = H5Screate(H5S_SCALAR);
  hid_t attr = H5Acreate2(group, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(attr, type, &value);
  H5Aclose(attr);
  H5Sclose(space);
}

}    // namespace

/* fix ID group pdem/damage N file.h5 [threshold phi] [fields name ...] [globals name ...] */
FixDamageOutput::FixDamageOutput(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg)
{
  if (narg < 5)
    error->all(FLERR, "Illegal fix pdem/damage command: expected 'fix ID group pdem/damage N file.h5 "
                      "[threshold phi] [last yes|no] [compress 0-9] [fields c_ID v_name f_ID[k] ...] [globals c_ID[k] v_name ...]'");
  nevery = positive_int(arg[3]);
  if (nevery < 1)
    error->all(FLERR, "fix {}: N (every how many steps) must be a positive integer, got '{}'", style, arg[3]);
  file = arg[4];
  if (!utils::strmatch(file, "\\.h5$") && !utils::strmatch(file, "\\.hdf5$"))
    error->all(FLERR, "fix {}: the file name must end in .h5 or .hdf5, got '{}'", style, file);
  xdmf_file = file.substr(0, file.rfind('.')) + ".xmf";

  for (int iarg = 5; iarg < narg; iarg++) {
    const std::string key = arg[iarg];
    if (key == "threshold") {
      if (iarg + 1 >= narg || !utils::is_double(arg[iarg + 1]))
        error->all(FLERR, "fix {}: keyword threshold expects a damage value in [0,1)", style);
      threshold = text_to_double(arg[++iarg]);
      if (!(threshold >= 0.0 && threshold < 1.0))
        error->all(FLERR, "fix {}: keyword threshold expects a damage value in [0,1), got {}", style, threshold);
    } else if (key == "compress") {
      if (iarg + 1 >= narg || !utils::is_integer(arg[iarg + 1]))
        error->all(FLERR, "fix {}: keyword compress expects a deflate level 0-9 (0: none)", style);
      deflate_level = utils::inumeric(FLERR, arg[++iarg], false, lmp);
      if (deflate_level < 0 || deflate_level > 9)
        error->all(FLERR, "fix {}: keyword compress expects a deflate level 0-9 (0: none), got {}", style, deflate_level);
    } else if (key == "last") {
      last_snapshot = ArgReader{error, lmp, std::string("fix ") + style}.yes_no(narg, arg, iarg);
      iarg++;
    } else if (key == "fields" || key == "globals") {
      // Names up to the next keyword: per-atom fields, or global values written as attributes.
      const bool global = key == "globals";
      const int first = iarg + 1;
      for (iarg++; iarg < narg && !is_keyword(arg[iarg]); iarg++) {
        const std::string name = arg[iarg];
        static const std::regex form("[cfv]_[A-Za-z0-9_]+(\\[[1-9][0-9]*\\])?");
        if (!std::regex_match(name, form))
          error->all(FLERR, "fix {}: {} name '{}' must be c_ID, f_ID or v_name, with an optional [column]", style,
                     global ? "global" : "field", name);
        Field f;
        f.label = name;
        f.kind = name[0];
        const size_t bracket = name.find('[');
        f.id = name.substr(2, bracket == std::string::npos ? std::string::npos : bracket - 2);
        f.column = bracket == std::string::npos ? 0 : positive_int(name.substr(bracket + 1, name.size() - bracket - 2));
        if (bracket != std::string::npos && f.column < 1)
          error->all(FLERR, "fix {}: the column of {} name '{}' is too large", style, global ? "global" : "field", name);
        (global ? globals : fields).push_back(f);
      }
      if (iarg == first) error->all(FLERR, "fix {}: keyword {} needs at least one name", style, key);
      iarg--;
    } else {
      error->all(FLERR, "fix {}: unknown keyword '{}' (known: threshold last compress fields globals)", style, key);
    }
  }
  if (!atom->vfrac_flag)
    error->all(FLERR, "fix {} needs the reference positions of atom style peri: use 'atom_style peri' or "
                      "'atom_style hybrid sphere peri'", style);
}

int FixDamageOutput::setmask() { return END_OF_STEP | POST_RUN; }

// `last yes`: the state a run ends in, whatever its step, is written too.
void FixDamageOutput::post_run()
{
  if (last_snapshot && last_written != update->ntimestep) write_snapshot();
}

void FixDamageOutput::init()
{
  // Two fixes on one file would interleave their snapshots, and each rewrite the sidecar with its
  // own half of them.
  // (out.h5 and out.hdf5 share the sidecar out.xmf.)
  const auto normal = [](const std::string &path) { return std::filesystem::absolute(path).lexically_normal(); };
  for (Fix *fix : modify->get_fix_list()) {
    const auto *other = dynamic_cast<const FixDamageOutput *>(fix);
    if (!other || other == this) continue;
    if (normal(other->file) == normal(file) || normal(other->xdmf_file) == normal(xdmf_file))
      error->all(FLERR, "fix {} {}: fix {} writes {} too (or its sidecar {}); give each fix {} its own file", style,
                 id, other->id, other->file, other->xdmf_file, style);
  }
  // The sidecar must be writable before the first snapshot: a directory of its name, or a folder
  // without write access, would leave the HDF5 file without its index.
  int sidecar_writable = 1;
  if (comm->me == 0) {
    std::error_code ec;
    sidecar_writable = !std::filesystem::is_directory(xdmf_file, ec) && std::ofstream(xdmf_file, std::ios::app).good();
  }
  MPI_Bcast(&sidecar_writable, 1, MPI_INT, 0, world);
  if (!sidecar_writable)
    error->all(FLERR, "fix {}: cannot write its XDMF sidecar {} (a directory of that name, or no write access)",
               style, xdmf_file);
  for (const Field &g : globals) check_global(g);
  for (const Field &f : fields) {
    if (f.kind == 'c') {
      Compute *c = modify->get_compute_by_id(f.id);
      if (!c) error->all(FLERR, "fix {}: field {}: no compute with ID {}", style, f.label, f.id);
      if (!c->peratom_flag) error->all(FLERR, "fix {}: field {}: compute {} has no per-atom data", style, f.label, f.id);
      if ((f.column == 0) != (c->size_peratom_cols == 0) || f.column > c->size_peratom_cols)
        error->all(FLERR, "fix {}: field {}: compute {} has {} per-atom columns", style, f.label, f.id,
                   c->size_peratom_cols);
    } else if (f.kind == 'f') {
      Fix *fx = modify->get_fix_by_id(f.id);
      if (!fx) error->all(FLERR, "fix {}: field {}: no fix with ID {}", style, f.label, f.id);
      if (!fx->peratom_flag) error->all(FLERR, "fix {}: field {}: fix {} has no per-atom data", style, f.label, f.id);
      if ((f.column == 0) != (fx->size_peratom_cols == 0) || f.column > fx->size_peratom_cols)
        error->all(FLERR, "fix {}: field {}: fix {} has {} per-atom columns", style, f.label, f.id,
                   fx->size_peratom_cols);
      if (nevery % fx->peratom_freq)
        error->all(FLERR, "fix {}: field {}: fix {} is not computed every {} steps", style, f.label, f.id, nevery);
    } else {
      const int ivar = input->variable->find(f.id.c_str());
      if (ivar < 0) error->all(FLERR, "fix {}: field {}: no variable {}", style, f.label, f.id);
      if (!input->variable->atomstyle(ivar))
        error->all(FLERR, "fix {}: field {}: variable {} is not atom-style", style, f.label, f.id);
      if (f.column) error->all(FLERR, "fix {}: field {}: a variable takes no [column]", style, f.label);
    }
  }
}

// A global value for `globals`: a compute's or fix's scalar (no column) or vector element, or an
// equal-style variable; checked in init() so that the snapshot never meets a missing source.
void FixDamageOutput::check_global(const Field &g) const
{
  if (g.kind == 'c') {
    Compute *c = modify->get_compute_by_id(g.id);
    if (!c) error->all(FLERR, "fix {}: global {}: no compute with ID {}", style, g.label, g.id);
    if (g.column == 0 && !c->scalar_flag)
      error->all(FLERR, "fix {}: global {}: compute {} has no global scalar", style, g.label, g.id);
    if (g.column > 0 && (!c->vector_flag || g.column > c->size_vector))
      error->all(FLERR, "fix {}: global {}: compute {} has no global vector element {}", style, g.label, g.id,
                 g.column);
  } else if (g.kind == 'f') {
    Fix *fx = modify->get_fix_by_id(g.id);
    if (!fx) error->all(FLERR, "fix {}: global {}: no fix with ID {}", style, g.label, g.id);
    if (g.column == 0 && !fx->scalar_flag)
      error->all(FLERR, "fix {}: global {}: fix {} has no global scalar", style, g.label, g.id);
    if (g.column > 0 && (!fx->vector_flag || g.column > fx->size_vector))
      error->all(FLERR, "fix {}: global {}: fix {} has no global vector element {}", style, g.label, g.id,
                 g.column);
    if (nevery % fx->global_freq)
      error->all(FLERR, "fix {}: global {}: fix {} is not computed every {} steps", style, g.label, g.id, nevery);
  } else {
    const int ivar = input->variable->find(g.id.c_str());
    if (ivar < 0) error->all(FLERR, "fix {}: global {}: no variable {}", style, g.label, g.id);
    if (!input->variable->equalstyle(ivar))
      error->all(FLERR, "fix {}: global {}: variable {} is not equal-style", style, g.label, g.id);
    if (g.column) error->all(FLERR, "fix {}: global {}: a variable takes no [column]", style, g.label);
  }
}

// Collective: every rank evaluates (computes reduce over ranks); rank 0 writes the values.
double FixDamageOutput::global_value(const Field &g) const
{
  if (g.kind == 'c') {
    Compute *c = modify->get_compute_by_id(g.id);
    if (g.column == 0) {
      if (c->invoked_scalar != update->ntimestep) c->compute_scalar();
      return c->scalar;
    }
    if (c->invoked_vector != update->ntimestep) c->compute_vector();
    return c->vector[g.column - 1];
  }
  if (g.kind == 'f') {
    Fix *fx = modify->get_fix_by_id(g.id);
    return g.column == 0 ? fx->compute_scalar() : fx->compute_vector(g.column - 1);
  }
  return input->variable->compute_equal(input->variable->find(g.id.c_str()));
}

void FixDamageOutput::setup(int)
{
  // A run that starts past step 0 (after read_restart) appends; a run from step 0 starts the file.
  if (comm->me == 0 && snapshots.empty()) {
    if (update->ntimestep > 0 && file_exists(file)) {
      hid_t h5 = open_file(file, H5F_ACC_RDWR);
      if (h5 < 0) error->one(FLERR, "fix {}: cannot open {} to append to it", style, file);
      H5Literate(h5, H5_INDEX_NAME, H5_ITER_INC, nullptr,
                 [](hid_t root, const char *name, const H5L_info_t *, void *data) -> herr_t {
                   auto *list = static_cast<std::vector<std::pair<bigint, int>> *>(data);
                   if (std::strncmp(name, "step_", 5) != 0) return 0;
                   hid_t set = H5Dopen2(root, (std::string(name) + "/id").c_str(), H5P_DEFAULT);
                   hid_t space = H5Dget_space(set);
                   hsize_t n = 0;
                   H5Sget_simple_extent_dims(space, &n, nullptr);
                   H5Sclose(space);
                   H5Dclose(set);
                   list->emplace_back(std::stoll(name + 5), static_cast<int>(n));
                   return 0;
                 },
                 &snapshots);
      // Snapshots beyond the restart point belong to the run that went on from it (killed, or
      // continued from an earlier restart file): removed, so that the file holds one history.
      for (const auto &s : snapshots)
        if (s.first > update->ntimestep) H5Ldelete(h5, group_name(s.first).c_str(), H5P_DEFAULT);
      H5Fclose(h5);
      snapshots.erase(std::remove_if(snapshots.begin(), snapshots.end(),
                                     [&](const auto &s) { return s.first > update->ntimestep; }),
                      snapshots.end());
    } else {
      hid_t h5 = create_file(file);
      if (h5 < 0) error->one(FLERR, "fix {}: cannot create {}", style, file);
      H5Fclose(h5);
    }
  }
  if (update->ntimestep % nevery == 0 && last_written != update->ntimestep) write_snapshot();
}

void FixDamageOutput::end_of_step()
{
  if (update->ntimestep % nevery == 0 && last_written != update->ntimestep) write_snapshot();
}

std::vector<double> FixDamageOutput::field_values(const Field &f) const
{
  const int nlocal = atom->nlocal;
  std::vector<double> out(nlocal, 0.0);
  const double *vector = nullptr;
  double **array = nullptr;
  if (f.kind == 'c') {
    Compute *c = modify->get_compute_by_id(f.id);
    if (c->invoked_peratom != update->ntimestep) c->compute_peratom();
    vector = c->vector_atom, array = c->array_atom;
  } else if (f.kind == 'f') {
    Fix *fx = modify->get_fix_by_id(f.id);
    vector = fx->vector_atom, array = fx->array_atom;
  } else {
    input->variable->compute_atom(input->variable->find(f.id.c_str()), igroup, out.data(), 1, 0);
    return out;
  }
  for (int i = 0; i < nlocal; i++) out[i] = f.column ? array[i][f.column - 1] : vector[i];
  return out;
}

void FixDamageOutput::write_snapshot()
{
  profile::Scope timer(profile::output);
  last_written = update->ntimestep;
  modify->clearstep_compute();
  auto *bonds = FixBonds::find(modify);
  const int nlocal = atom->nlocal, nfields = static_cast<int>(fields.size());
  const int per_point = base_values + nfields;
  std::vector<std::vector<double>> extra;
  for (const Field &f : fields) extra.push_back(field_values(f));
  std::vector<double> global_values;
  for (const Field &g : globals) global_values.push_back(global_value(g));

  // This rank's points, packed.
  std::vector<double> mine;
  double **x = atom->x, **v = atom->v, **x0 = atom->x0;
  for (int i = 0; i < nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    const double damage = (bonds && bonds->built) ? bonds->damage(i) : 0.0;
    if (threshold >= 0.0 && !(damage > threshold)) continue;
    double unwrapped[3];
    domain->unmap(x[i], atom->image[i], unwrapped);
    mine.push_back(static_cast<double>(atom->tag[i]));
    mine.push_back(atom->type[i]);
    for (int k = 0; k < 3; k++) mine.push_back(x0[i][k]);
    for (int k = 0; k < 3; k++) mine.push_back(x[i][k]);
    for (int k = 0; k < 3; k++) mine.push_back(unwrapped[k] - x0[i][k]);
    for (int k = 0; k < 3; k++) mine.push_back(v[i][k]);
    mine.push_back(damage);
    mine.push_back(atom->rmass_flag ? atom->rmass[i] : atom->mass[atom->type[i]]);
    mine.push_back(atom->vfrac[i]);
    for (int f = 0; f < nfields; f++) mine.push_back(extra[f][i]);
  }
  modify->addstep_compute(update->ntimestep + nevery);

  // Gather to rank 0, which writes with serial HDF5 (see the doc page for why).
  const int count = static_cast<int>(mine.size());
  std::vector<int> counts(comm->nprocs), offsets(comm->nprocs, 0);
  MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, world);
  std::vector<double> all;
  if (comm->me == 0) {
    std::partial_sum(counts.begin(), counts.end() - 1, offsets.begin() + 1);
    all.resize(offsets.back() + counts.back());
  }
  MPI_Gatherv(mine.data(), count, MPI_DOUBLE, all.data(), counts.data(), offsets.data(), MPI_DOUBLE, 0, world);
  if (comm->me != 0) return;

  const int n = static_cast<int>(all.size() / per_point);
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return all[a * per_point] < all[b * per_point]; });
  std::vector<long long> ids(n), types(n);
  std::vector<double> x0s(3 * n), xs(3 * n), us(3 * n), vs(3 * n), damage(n), mass(n), volume(n);
  std::vector<std::vector<double>> extras(nfields, std::vector<double>(n));
  for (int k = 0; k < n; k++) {
    const double *p = &all[order[k] * per_point];
    ids[k] = static_cast<long long>(p[0]);
    types[k] = static_cast<long long>(p[1]);
    for (int d = 0; d < 3; d++) x0s[3 * k + d] = p[2 + d], xs[3 * k + d] = p[5 + d], us[3 * k + d] = p[8 + d],
                                vs[3 * k + d] = p[11 + d];
    damage[k] = p[14];
    mass[k] = p[15];
    volume[k] = p[16];
    for (int f = 0; f < nfields; f++) extras[f][k] = p[base_values + f];
  }

  hid_t h5 = open_file(file, H5F_ACC_RDWR);
  if (h5 < 0) error->one(FLERR, "fix {}: cannot open {} for writing", style, file);
  const std::string name = group_name(update->ntimestep);
  if (H5Lexists(h5, name.c_str(), H5P_DEFAULT) > 0) H5Ldelete(h5, name.c_str(), H5P_DEFAULT);
  hid_t group = H5Gcreate2(h5, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  write_attribute<long long>(group, "step", H5T_NATIVE_LLONG, update->ntimestep);
  const double time = update->atime + (update->ntimestep - update->atimestep) * update->dt;
  write_attribute<double>(group, "time", H5T_NATIVE_DOUBLE, time);
  for (size_t k = 0; k < globals.size(); k++)
    write_attribute<double>(group, globals[k].label.c_str(), H5T_NATIVE_DOUBLE, global_values[k]);
  write_dataset(group, "id", ids, 1, deflate_level);
  write_dataset(group, "type", types, 1, deflate_level);
  write_dataset(group, "x0", x0s, 3, deflate_level);
  write_dataset(group, "x", xs, 3, deflate_level);
  write_dataset(group, "u", us, 3, deflate_level);
  write_dataset(group, "v", vs, 3, deflate_level);
  write_dataset(group, "damage", damage, 1, deflate_level);
  write_dataset(group, "mass", mass, 1, deflate_level);
  write_dataset(group, "volume", volume, 1, deflate_level);
  // The point cloud's cells, one vertex each (n x 1): readers that take an XDMF topology only with
  // its connectivity (meshio) need them; ParaView does not.
  std::vector<long long> vertices(n);
  std::iota(vertices.begin(), vertices.end(), 0LL);
  write_dataset(group, "vertex", vertices, 1, deflate_level, true);
  for (int f = 0; f < nfields; f++) write_dataset(group, fields[f].label.c_str(), extras[f], 1, deflate_level);
  H5Gclose(group);
  // Flushed and closed at every snapshot: a killed run keeps everything written so far.
  H5Fflush(h5, H5F_SCOPE_GLOBAL);
  H5Fclose(h5);

  snapshots.erase(std::remove_if(snapshots.begin(), snapshots.end(),
                                 [&](const auto &s) { return s.first == update->ntimestep; }),
                  snapshots.end());
  snapshots.emplace_back(update->ntimestep, n);
  std::sort(snapshots.begin(), snapshots.end());
  write_xdmf();
}

// The XDMF sidecar lists every snapshot of the HDF5 file as one time series of point clouds.
void FixDamageOutput::write_xdmf() const
{
  const std::string h5name = file.substr(file.find_last_of('/') + 1);
  std::ofstream out(xdmf_file);
  if (!out) error->one(FLERR, "fix {}: cannot write the XDMF sidecar {} of {}", style, xdmf_file, file);
  out << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
      << "  <Grid Name=\"pdem\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  hid_t h5 = open_file(file, H5F_ACC_RDONLY);
  for (const auto &[step, n] : snapshots) {
    const std::string name = group_name(step);
    double time = 0.0;
    if (h5 >= 0 && H5Aexists_by_name(h5, name.c_str(), "time", H5P_DEFAULT) > 0) {
      hid_t attr = H5Aopen_by_name(h5, name.c_str(), "time", H5P_DEFAULT, H5P_DEFAULT);
      H5Aread(attr, H5T_NATIVE_DOUBLE, &time);
      H5Aclose(attr);
    }
    // Snapshots written before the vertex dataset existed (a file appended to) keep the bare form.
    auto topology = [&](const std::string &group, int count) {
      if (h5 < 0 || H5Lexists(h5, (group + "/vertex").c_str(), H5P_DEFAULT) <= 0)
        return fmt::format("    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{}\"/>\n", count);
      return fmt::format("    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{0}\" NodesPerElement=\"1\">"
                         "<DataItem Dimensions=\"{0} 1\" NumberType=\"Int\" Precision=\"8\" Format=\"HDF\">{1}:/{2}/vertex"
                         "</DataItem></Topology>\n",
                         count, h5name, group);
    };
    auto item = [&](const std::string &dataset, int cols, const char *number) {
      return fmt::format("<DataItem Dimensions=\"{}{}\" NumberType=\"{}\" Precision=\"8\" Format=\"HDF\">{}:/{}/{}"
                         "</DataItem>",
                         n, cols > 1 ? " " + std::to_string(cols) : "", number, h5name, name, dataset);
    };
    out << fmt::format("   <Grid Name=\"{}\" GridType=\"Uniform\">\n    <Time Value=\"{:.17g}\"/>\n", name, time)
        << topology(name, n)
        << "    <Geometry GeometryType=\"XYZ\">" << item("x", 3, "Float") << "</Geometry>\n";
    auto attribute = [&](const std::string &label, const std::string &dataset, int cols, const char *number) {
      out << fmt::format("    <Attribute Name=\"{}\" AttributeType=\"{}\" Center=\"Node\">{}</Attribute>\n", label,
                         cols == 3 ? "Vector" : "Scalar", item(dataset, cols, number));
    };
    attribute("id", "id", 1, "Int");
    attribute("type", "type", 1, "Int");
    attribute("damage", "damage", 1, "Float");
    attribute("displacement", "u", 3, "Float");
    attribute("velocity", "v", 3, "Float");
    for (const Field &f : fields) attribute(f.label, f.label, 1, "Float");
    out << "   </Grid>\n";
  }
  if (h5 >= 0) H5Fclose(h5);
  out << "  </Grid>\n </Domain>\n</Xdmf>\n";
}

}    // namespace PDEM
