// SPDX-License-Identifier: GPL-3.0-or-later
//
// File I/O that never leaves a half-written file: data goes to a temporary
// file beside the target, is flushed to disk and renamed over it.
#pragma once

#include <catageo/export.hpp>

#include <string>

namespace catageo {

/// Writes `content` to `path` atomically. Throws IoError naming the path.
/// With overwrite = false an existing file is an error and is not touched.
CATAGEO_EXPORT void writeFileAtomically(const std::string& path, const std::string& content,
                                        bool overwrite = true);

/// Reads a whole file. Throws IoError naming the path.
CATAGEO_EXPORT std::string readFile(const std::string& path);

}  // namespace catageo
