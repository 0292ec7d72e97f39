#pragma once
// Numbers in messages and files, and the positive-and-finite check of option values: one
// place, so every error message and table writes a number the same way.
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace ccplan::detail {

/** \brief The calling thread's one formatting stream, reset to a new stream's state (flags,
 *  precision, width, fill, the global locale, empty). Making a stream costs more than writing
 *  a number into it, and a short solve's message writes several. */
inline std::ostringstream& formatStream() {
  thread_local std::ostringstream os;
  os.str(std::string());
  os.clear();
  os.flags(std::ios_base::skipws | std::ios_base::dec);
  os.precision(6);
  os.width(0);
  os.fill(' ');
  os.imbue(std::locale());
  return os;
}

/** \brief v with `significant` significant digits, as printf's %g (1e+20, 0.25, nan). */
inline std::string formatNumber(double v, int significant = 10) {
  std::ostringstream& os = formatStream();
  os.precision(significant);
  os << v;
  return os.str();
}

/** \brief v with `decimals` digits after the point (12.500). */
inline std::string formatFixed(double v, int decimals) {
  std::ostringstream& os = formatStream();
  os.setf(std::ios::fixed);
  os.precision(decimals);
  os << v;
  return os.str();
}

/** \brief Throws std::invalid_argument "WHAT must be > 0 and finite (got V)" unless v is. */
inline void requirePositive(double v, const std::string& what) {
  if (!(v > 0.0) || !std::isfinite(v))
    throw std::invalid_argument(what + " must be > 0 and finite (got " + formatNumber(v, 9) + ")");
}

}  // namespace ccplan::detail
