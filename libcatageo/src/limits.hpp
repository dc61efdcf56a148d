// SPDX-License-Identifier: GPL-3.0-or-later
//
// What the documented size limits share: reading them from the
// environment, and the error that says how to raise the pixel limit.
// Internal to the library.
#pragma once

#include <string>

namespace catageo::detail {

/// The value of environment variable `name` when it is a positive integer,
/// else `fallback`.
long long positiveFromEnvironment(const char* name, long long fallback);

/// Throws SizeLimitError naming `source`: `subject` (which says what has
/// which size) + " over the limit of N pixels; set CATAGEO_MAX_PIXELS to
/// raise it".
[[noreturn]] void throwOverPixelLimit(const std::string& source, const std::string& subject);

}  // namespace catageo::detail
