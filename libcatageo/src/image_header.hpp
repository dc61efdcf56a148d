// SPDX-License-Identifier: GPL-3.0-or-later
//
// The format and size an encoded image declares, read from its first bytes
// without decoding it: readImage refuses images beyond its limit before a
// decoder allocates anything. Internal to the library.
#pragma once

#include <string>

namespace catageo::detail {

enum class ImageFormat { Unknown, Png, Jpeg, Bmp, Pnm, Tiff, WebP };

/// The format recognised from the signature, or Unknown.
ImageFormat sniffFormat(const std::string& bytes);

/// A readable name ("PNG", "JPEG", ...).
const char* formatName(ImageFormat f);

/// The width and height the header declares; false when the header is
/// too short or malformed to tell.
bool declaredSize(const std::string& bytes, ImageFormat f, unsigned long& width, unsigned long& height);

}  // namespace catageo::detail
