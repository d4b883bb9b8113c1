// Keyword/value parsing for PDEM commands, with LAMMPS errors that name the command, the keyword
// and the expected form, instead of the generic "Expected floating point parameter".
#ifndef PDEM_COMMON_PARSE_H
#define PDEM_COMMON_PARSE_H

#include "error.h"
#include "utils.h"

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>

namespace PDEM {

// strtod and strtoll, not std::stod and std::stoi: those throw std::out_of_range for 1e400 or
// 99999999999, which LAMMPS does not catch (the run would abort without naming the argument).
// Overflow gives inf here, which the callers refuse as not finite.
inline double text_to_double(const std::string &text) { return std::strtod(text.c_str(), nullptr); }

// A whole number in [1, INT_MAX], or 0 when `text` is not one.
inline int positive_int(const std::string &text)
{
  if (!LAMMPS_NS::utils::is_integer(text)) return 0;
  errno = 0;
  const long long value = std::strtoll(text.c_str(), nullptr, 10);
  if (errno == ERANGE || value < 1 || value > INT_MAX) return 0;
  return static_cast<int>(value);
}

enum class Range { Any, Positive, NonNegative, UnitInterval /* (0,1] */ };

// A coefficient the deck did not give is NaN until the style mixes or defaults it.
constexpr double not_given = std::numeric_limits<double>::quiet_NaN();
inline bool given(double v) { return !std::isnan(v); }

// Whether a pair_coeff line for types ilo..ihi x jlo..jhi (J >= I) sets some type's own pair I I.
inline bool covers_diagonal(int ilo, int ihi, int jlo, int jhi)
{
  for (int i = ilo; i <= ihi; i++)
    if (i >= jlo && i <= jhi) return true;
  return false;
}

struct ArgReader {
  LAMMPS_NS::Error *error;
  LAMMPS_NS::LAMMPS *lmp;
  std::string command;    // e.g. "pair_coeff (pdem/pmb)"

  // Value of `keyword`, which sits at arg[iarg]; its value is arg[iarg + 1]. For a keyword with
  // several values, `key_name` names it in the messages while iarg points before the value read.
  double number(int narg, char **arg, int iarg, Range range, const char *meaning, const char *key_name = nullptr) const
  {
    const std::string key = key_name ? key_name : arg[iarg];
    if (iarg + 1 >= narg)
      error->all(FLERR, "{}: keyword {} needs a value ({})", command, key, meaning);
    const std::string text = arg[iarg + 1];
    if (!LAMMPS_NS::utils::is_double(text))
      error->all(FLERR, "{}: keyword {} expects a number ({}), got '{}'", command, key, meaning, text);
    const double value = text_to_double(text);
    const char *want = nullptr;
    if (!std::isfinite(value)) want = "a finite number";
    else if (range == Range::Positive && !(value > 0.0)) want = "a positive number";
    else if (range == Range::NonNegative && !(value >= 0.0)) want = "a number >= 0";
    else if (range == Range::UnitInterval && !(value > 0.0 && value <= 1.0)) want = "a number in (0,1]";
    if (want) error->all(FLERR, "{}: keyword {} expects {} ({}), got {}", command, key, want, meaning, text);
    return value;
  }

  bool yes_no(int narg, char **arg, int iarg) const
  {
    const std::string key = arg[iarg];
    if (iarg + 1 >= narg) error->all(FLERR, "{}: keyword {} needs a value (yes or no)", command, key);
    const std::string text = arg[iarg + 1];
    if (text == "yes" || text == "on") return true;
    if (text == "no" || text == "off") return false;
    error->all(FLERR, "{}: keyword {} expects yes or no, got '{}'", command, key, text);
    return false;
  }
};

}    // namespace PDEM

#endif
