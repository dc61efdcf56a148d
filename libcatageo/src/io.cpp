// SPDX-License-Identifier: GPL-3.0-or-later
#include <catageo/error.hpp>
#include <catageo/io.hpp>

#include "image_header.hpp"
#include "limits.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <atomic>
#include <cstdlib>
#include <cerrno>
#include <csignal>
#include <iostream>
#include <limits>
#include <cstring>
#include <fstream>
#include <sstream>

#include <fcntl.h>
#include <stdio.h>
#include <sys/stat.h>
#include <unistd.h>

namespace catageo {
namespace {

std::string sysError() { return std::strerror(errno); }

// Temporary files being written, for the interrupt handler: fixed storage
// and atomic flags, because a signal handler may only read such memory.
constexpr int kMaxPending = 64;
constexpr size_t kMaxPath = 4096;
char g_pending[kMaxPending][kMaxPath];
std::atomic<int> g_pending_used[kMaxPending];

int registerPending(const std::string& path) {
  if (path.size() >= kMaxPath) return -1;
  for (int i = 0; i < kMaxPending; ++i) {
    int expected = 0;
    if (g_pending_used[i].compare_exchange_strong(expected, 2)) {  // 2: being filled
      std::memcpy(g_pending[i], path.c_str(), path.size() + 1);
      g_pending_used[i].store(1);
      return i;
    }
  }
  return -1;  // more concurrent writes than slots: this one is not cleaned on a signal
}

void unregisterPending(int slot) {
  if (slot >= 0) g_pending_used[slot].store(0);
}

extern "C" void removePendingAndReraise(int sig) {
  for (int i = 0; i < kMaxPending; ++i)
    if (g_pending_used[i].load() == 1) ::unlink(g_pending[i]);
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

// The process's umask, read once (umask() can only be read by setting it).
mode_t processUmask() {
  static const mode_t mask = [] {
    const mode_t m = ::umask(0);
    ::umask(m);
    return m;
  }();
  return mask;
}

std::string directoryOf(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

std::string baseName(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

}  // namespace

void writeFileAtomically(const std::string& path, const std::string& content, bool overwrite) {
  if (path.empty()) throw IoError(path, IoError::Operation::Write, "empty output path");
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) throw IoError(path, IoError::Operation::Write, "is a directory");
    if (!overwrite) throw IoError(path, IoError::Operation::Write, "exists (use --overwrite to replace it)");
  }
  // The temporary file sits beside the target so that rename() is atomic.
  std::string tmp = directoryOf(path) + "/." + baseName(path) + ".tmp-XXXXXX";
  const int fd = ::mkstemp(tmp.data());
  if (fd < 0) throw IoError(path, IoError::Operation::Write, "cannot create a file in its directory: " + sysError());
  const int slot = registerPending(tmp);
  auto fail = [&](const std::string& what) {
    const std::string why = sysError();
    ::unlink(tmp.c_str());
    unregisterPending(slot);
    throw IoError(path, IoError::Operation::Write, what + why);
  };
  const char* p = content.data();
  size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      ::close(fd);
      fail("write failed: ");
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
  // mkstemp creates 0600; give the file the usual permissions.
  ::fchmod(fd, 0666 & ~processUmask());
  if (::fsync(fd) != 0) {
    ::close(fd);
    fail("write failed: ");
  }
  if (::close(fd) != 0) fail("write failed: ");
  if (::rename(tmp.c_str(), path.c_str()) != 0) fail("cannot replace: ");
  unregisterPending(slot);
}

void installInterruptCleanup() {
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction sa {};
    sa.sa_handler = removePendingAndReraise;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0;
    ::sigaction(sig, &sa, nullptr);
  }
}

std::string readFile(const std::string& path) {
  if (path == "-") {
    std::ostringstream ss;
    ss << std::cin.rdbuf();
    return ss.str();
  }
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
    throw IoError(path, IoError::Operation::Read, "is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path, IoError::Operation::Read, std::string("cannot open: ") + sysError());
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw IoError(path, IoError::Operation::Read, "read failed");
  return ss.str();
}

long long detail::positiveFromEnvironment(const char* name, long long fallback) {
  const char* env = std::getenv(name);
  if (env && *env) {
    char* end = nullptr;
    const long long v = std::strtoll(env, &end, 10);
    if (end && *end == '\0' && v > 0) return v;
  }
  return fallback;
}

long long maxImagePixels() { return detail::positiveFromEnvironment("CATAGEO_MAX_PIXELS", 64LL * 1024 * 1024); }

void detail::throwOverPixelLimit(const std::string& source, const std::string& subject) {
  throw SizeLimitError(source, subject + " over the limit of " + std::to_string(maxImagePixels()) +
                                   " pixels; set CATAGEO_MAX_PIXELS to raise it",
                       maxImagePixels());
}

cv::Mat decodeImage(const std::string& bytes, const std::string& name, int flags) {
  using detail::ImageFormat;
  if (bytes.empty()) throw DataError(name, "", "empty file, not an image");
  const ImageFormat format = detail::sniffFormat(bytes);
  if (format == ImageFormat::Unknown)
    throw DataError(name, "", "not an image in a format catageo reads (PNG, JPEG, TIFF, BMP, PNM, WebP)");
  if (format == ImageFormat::Jpeg) {
    // libjpeg "recovers" a truncated file with grey: refuse it instead.
    size_t end = bytes.size();
    while (end > 2 && bytes[end - 1] == '\0') --end;
    if (end < 4 || static_cast<unsigned char>(bytes[end - 2]) != 0xFF ||
        static_cast<unsigned char>(bytes[end - 1]) != 0xD9)
      throw DataError(name, "", "truncated JPEG (no end-of-image marker)");
  }
  // The size is checked before a decoder allocates anything.
  unsigned long w = 0, h = 0;
  if (!detail::declaredSize(bytes, format, w, h))
    throw DataError(name, "", std::string("not an image OpenCV can decode: its ") + detail::formatName(format) +
                                  " header is truncated or malformed");
  if (w == 0 || h == 0)
    throw DataError(name, "", "the image declares a size of " + std::to_string(w) + "x" + std::to_string(h));
  const double pixels = static_cast<double>(w) * static_cast<double>(h);
  if (pixels > static_cast<double>(maxImagePixels()))
    detail::throwOverPixelLimit(name, "the image declares " + std::to_string(w) + "x" + std::to_string(h) + " pixels,");
  if (bytes.size() > static_cast<size_t>(std::numeric_limits<int>::max()))
    throw DataError(name, "", "the file is over 2 GiB");
  cv::Mat img;
  try {
    img = cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8U, const_cast<char*>(bytes.data())), flags);
  } catch (const cv::Exception& e) {
    throw DataError(name, "", "cannot decode the image: " + e.err);
  }
  if (img.empty()) throw DataError(name, "", "not an image OpenCV can decode (or truncated)");
  // A decoder may disagree with the header we read (several frames, a
  // sub-image): the decoded size counts.
  if (static_cast<double>(img.total()) > static_cast<double>(maxImagePixels()))
    detail::throwOverPixelLimit(name, "the image has " + std::to_string(img.cols) + "x" + std::to_string(img.rows) +
                                          " pixels,");
  return img;
}

cv::Mat readImage(const std::string& path, int flags) { return decodeImage(readFile(path), path, flags); }

cv::Mat readMask(const std::string& path) {
  const cv::Mat m = readImage(path, cv::IMREAD_UNCHANGED);
  if (m.depth() != CV_8U)
    throw DataError(path, "", "a mask must be an 8-bit image (255 = free), got a deeper one");
  if (m.channels() == 1) return m;
  // Grey stored as colour (as renderers write it) is a mask; colour is not.
  std::vector<cv::Mat> c;
  cv::split(m, c);
  if (c.size() >= 3 && cv::countNonZero(c[0] != c[1]) == 0 && cv::countNonZero(c[0] != c[2]) == 0) return c[0];
  throw DataError(path, "", "a mask must be a grey 8-bit image (255 = free), got a colour image");
}

void writeImage(const std::string& path, const cv::Mat& image, bool overwrite, const std::string& format) {
  std::string ext = format;
  if (ext.empty()) {
    const auto dot = path.find_last_of('.');
    const auto slash = path.find_last_of('/');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash))
      throw InvalidArgument(path + ": no file extension to choose an image format from");
    ext = path.substr(dot);
  }
  std::vector<uchar> buffer;
  try {
    if (!cv::imencode(ext, image, buffer)) throw InvalidArgument(path + ": cannot encode as " + ext);
  } catch (const cv::Exception& e) {
    throw InvalidArgument(path + ": cannot encode as " + ext + ": " + e.err);
  }
  const std::string bytes(buffer.begin(), buffer.end());
  if (path == "-") {
    std::cout.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    std::cout.flush();
    if (!std::cout) throw IoError(path, IoError::Operation::Write, "write to stdout failed");
    return;
  }
  writeFileAtomically(path, bytes, overwrite);
}

}  // namespace catageo
