// SPDX-License-Identifier: GPL-3.0-or-later
//
// What the library's messages share: numbers as they are printed in them.
// Internal to the library.
#pragma once

#include <sstream>
#include <string>

namespace catageo::detail {

/// A number with up to 10 significant digits, as messages quote it
/// ("1e+308", "0.8823529412", "399.5").
inline std::string num(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

}  // namespace catageo::detail
