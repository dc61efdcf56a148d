// SPDX-License-Identifier: GPL-3.0-or-later
//
// The format and size an encoded image declares, read from its first bytes
// without decoding it: readImage refuses images beyond its limit before a
// decoder allocates anything, and before it reads the rest of the file.
// Internal to the library.
#pragma once

#include <cstddef>
#include <string>

namespace catageo::detail {

enum class ImageFormat { Unknown, Png, Jpeg, Bmp, Pnm, Tiff, WebP };

/// The format recognised from the signature, or Unknown.
ImageFormat sniffFormat(const std::string& bytes);

/// A readable name ("PNG", "JPEG", ...).
const char* formatName(ImageFormat f);

/// What the first bytes of an image say about its size.
enum class HeaderStatus {
  Size,      ///< width and height are known
  NeedMore,  ///< the bytes end before the size: more of the file may tell
  Malformed  ///< the header is broken (or hides its size from the decoder's view)
};

/// The width and height the header declares, read as the decoder reads
/// them (the first JPEG frame header after standalone markers, the TIFF
/// size tags given once each).
HeaderStatus declaredSize(const std::string& bytes, ImageFormat f, unsigned long& width, unsigned long& height);

/// How far into a file of this format its size may lie: 16 MiB, except in
/// TIFF, whose directory may follow the image data (then `max_bytes`).
size_t headerSearchBytes(ImageFormat f, size_t max_bytes);

}  // namespace catageo::detail
