// SPDX-License-Identifier: GPL-3.0-or-later
//
// File I/O that never leaves a half-written file: data goes to a temporary
// file beside the target, is flushed to disk and renamed over it.
#pragma once

#include <catageo/export.hpp>

#include <opencv2/core.hpp>

#include <string>

namespace catageo {

/// Writes `content` to `path` atomically. Throws IoError naming the path.
/// With overwrite = false an existing file is an error and is not touched.
CATAGEO_EXPORT void writeFileAtomically(const std::string& path, const std::string& content,
                                        bool overwrite = true);

/// Installs SIGINT, SIGTERM and SIGHUP handlers that remove the temporary
/// files of writes in progress and then end the process as the signal
/// would: an interrupted program leaves neither a half-written output nor
/// a stray temporary file. For programs; a library user may prefer its own.
CATAGEO_EXPORT void installInterruptCleanup();

/// Reads a whole file ("-" reads stdin). Throws IoError naming the path.
CATAGEO_EXPORT std::string readFile(const std::string& path);

/// The largest image readImage decodes, in pixels: 64 Mpx, or the value of
/// the environment variable CATAGEO_MAX_PIXELS.
CATAGEO_EXPORT long long maxImagePixels();

/// Decodes an encoded image held in memory with OpenCV (cv::IMREAD_* flags);
/// `name` is the file or source named in errors. Reads PNG, JPEG, TIFF,
/// BMP, PNM/PAM and WebP; their size is read from the header and refused
/// beyond maxImagePixels() before anything is allocated. Throws DataError
/// for other formats, malformed headers, truncated JPEGs and data OpenCV
/// cannot decode.
CATAGEO_EXPORT cv::Mat decodeImage(const std::string& bytes, const std::string& name, int flags);

/// decodeImage of a file's content ("-" reads stdin). Throws IoError when
/// the file cannot be read.
CATAGEO_EXPORT cv::Mat readImage(const std::string& path, int flags);

/// Reads a free-space mask: an 8-bit grey image, non-zero = free (grey
/// stored as RGB is accepted; colour images are refused). Throws DataError
/// otherwise.
CATAGEO_EXPORT cv::Mat readMask(const std::string& path);

/// Encodes an image in the format of the path's extension (".png",
/// ".tiff", ...; `format` overrides it, e.g. for "-" = stdout) and writes it
/// atomically. Throws IoError, or InvalidArgument for an unknown format.
CATAGEO_EXPORT void writeImage(const std::string& path, const cv::Mat& image, bool overwrite = true,
                               const std::string& format = "");

}  // namespace catageo
