// SPDX-License-Identifier: GPL-3.0-or-later
//
// What the documented size limits share: reading them from the
// environment, the error that says how to raise the pixel limit, and reads
// that stop at a bound. Internal to the library.
#pragma once

#include <cstddef>
#include <string>

namespace catageo::detail {

/// The value of environment variable `name`, which must be a positive
/// decimal integer, or `fallback` when it is unset or empty. Throws
/// InvalidArgument naming the variable for any other value ("abc", "1e9",
/// "0", "-5").
long long positiveFromEnvironment(const char* name, long long fallback);

/// Throws SizeLimitError naming `source`: `subject` (which says what has
/// which size) + " over the limit of N pixels; set CATAGEO_MAX_PIXELS to
/// raise it".
[[noreturn]] void throwOverPixelLimit(const std::string& source, const std::string& subject);

/// Reads a file ("-" reads stdin) but never more than `max_bytes` + 1
/// bytes: beyond `max_bytes` it throws DataError naming the path, saying
/// that `what` is never that large. Throws IoError when it cannot be read.
std::string readBounded(const std::string& path, size_t max_bytes, const std::string& what);

}  // namespace catageo::detail
