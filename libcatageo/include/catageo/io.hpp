// SPDX-License-Identifier: GPL-3.0-or-later
//
// File I/O that never leaves a half-written file: data goes to a temporary
// file beside the target, is flushed to disk and renamed over it. Reads
// are bounded by the documented limits.
#pragma once

#include <catageo/export.hpp>

#include <opencv2/core.hpp>

#include <string>

namespace catageo {

/// Writes `content` to `path` atomically. Throws IoError naming the path.
/// Only regular files are replaced, and only with overwrite = true: a FIFO,
/// a device, a symbolic link or a directory at `path` is an error either
/// way. With overwrite = false the check and the rename are one atomic
/// step, so of several writers of the same path exactly one succeeds.
CATAGEO_EXPORT void writeFileAtomically(const std::string& path, const std::string& content,
                                        bool overwrite = true);

/// A file written in pieces that appears whole or not at all, with the
/// rules of writeFileAtomically: the pieces go to a temporary file beside
/// `path`; commit() renames it over `path`. Destroyed without commit() (an
/// error, an exception) it removes the temporary file. The constructor
/// already refuses what commit() would refuse.
class CATAGEO_EXPORT AtomicFile {
 public:
  explicit AtomicFile(const std::string& path, bool overwrite = true);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  /// Appends to the temporary file. Throws IoError.
  void write(const std::string& data);
  /// Flushes to disk and renames; afterwards the object is spent.
  void commit();
  const std::string& path() const noexcept { return path_; }

 private:
  void discard() noexcept;
  std::string path_, tmp_;
  bool overwrite_;
  int fd_ = -1;
  int slot_ = -1;
};

/// Installs SIGINT, SIGTERM and SIGHUP handlers that remove the temporary
/// files of writes in progress and then end the process as the signal
/// would: an interrupted program leaves neither a half-written output nor
/// a stray temporary file. For programs; a library user may prefer its own.
CATAGEO_EXPORT void installInterruptCleanup();

/// Reads a whole file ("-" reads stdin), however large: prefer readImage
/// and readCalibration, whose reads stop at their limits. Throws IoError
/// naming the path.
CATAGEO_EXPORT std::string readFile(const std::string& path);

/// The largest image readImage decodes, in pixels: 64 Mpx, or the value of
/// the environment variable CATAGEO_MAX_PIXELS (a positive integer; any
/// other value throws InvalidArgument).
CATAGEO_EXPORT long long maxImagePixels();

/// Decodes an encoded image held in memory with OpenCV (cv::IMREAD_* flags);
/// `name` is the file or source named in errors. Reads PNG, JPEG, TIFF,
/// BMP, PNM/PAM and WebP; their size is read from the header and refused
/// beyond maxImagePixels() before anything is allocated. Pixels are read as
/// stored: an EXIF orientation is not applied. Throws DataError for other
/// formats, malformed headers, truncated JPEGs and data OpenCV cannot
/// decode.
CATAGEO_EXPORT cv::Mat decodeImage(const std::string& bytes, const std::string& name, int flags);

/// decodeImage of a file's content ("-" reads stdin), read in pieces: a
/// file without an image signature is refused after its first bytes, and
/// no more is read than an image of the declared size can take (its
/// pixels at 32 bytes each, plus 16 MiB). Throws IoError when the file
/// cannot be read.
CATAGEO_EXPORT cv::Mat readImage(const std::string& path, int flags);

/// readImage that also refuses, from the header and before decoding, an
/// image whose size is not `expected` (DataError naming both sizes).
CATAGEO_EXPORT cv::Mat readImage(const std::string& path, int flags, cv::Size expected);

/// Whether the file starts with the signature of a format readImage reads
/// (it may still be truncated or corrupt). False for unreadable files.
CATAGEO_EXPORT bool isImageFile(const std::string& path);

/// Reads a free-space mask: an 8-bit grey image, non-zero = free (grey
/// stored as RGB is accepted; colour images are refused). Throws DataError
/// otherwise.
CATAGEO_EXPORT cv::Mat readMask(const std::string& path);

/// readMask that refuses, before decoding, a mask whose size is not `expected`.
CATAGEO_EXPORT cv::Mat readMask(const std::string& path, cv::Size expected);

/// Encodes an image in the format of the path's extension (".png",
/// ".tiff", ...; `format` overrides it, e.g. for "-" = stdout) and writes it
/// atomically. A format that cannot keep the image's depth is refused
/// (InvalidArgument) rather than converted: float maps go to TIFF only,
/// 16-bit images to PNG, TIFF or PNM, JPEG, BMP and WebP take 8 bits.
/// Throws IoError, or InvalidArgument for an unknown format.
CATAGEO_EXPORT void writeImage(const std::string& path, const cv::Mat& image, bool overwrite = true,
                               const std::string& format = "");

/// Throws what writeImage(path, an image of `type`, overwrite, format)
/// would throw before writing anything: a format that cannot keep the
/// type, an existing file without overwrite, a path that is not a regular
/// file. For checking outputs before the work that makes them.
CATAGEO_EXPORT void checkImageOutput(const std::string& path, int type, bool overwrite = true,
                                     const std::string& format = "");

}  // namespace catageo
