// SPDX-License-Identifier: GPL-3.0-or-later
#include <catageo/error.hpp>
#include <catageo/io.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <atomic>
#include <cstdlib>
#include <cerrno>
#include <csignal>
#include <iostream>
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

long long maxImagePixels() {
  const char* env = std::getenv("CATAGEO_MAX_PIXELS");
  if (env && *env) {
    char* end = nullptr;
    const long long v = std::strtoll(env, &end, 10);
    if (end && *end == '\0' && v > 0) return v;
  }
  return 64LL * 1024 * 1024;
}

namespace {

unsigned be16(const std::string& b, size_t i) {
  return (static_cast<unsigned char>(b[i]) << 8) | static_cast<unsigned char>(b[i + 1]);
}
unsigned long be32(const std::string& b, size_t i) { return (static_cast<unsigned long>(be16(b, i)) << 16) | be16(b, i + 2); }

// The size a PNG or JPEG declares in its header; false for other formats
// or a header too short to tell.
bool declaredSize(const std::string& b, unsigned long& w, unsigned long& h) {
  if (b.size() >= 24 && b.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0 && b.compare(12, 4, "IHDR") == 0) {
    w = be32(b, 16);
    h = be32(b, 20);
    return true;
  }
  if (b.size() >= 4 && static_cast<unsigned char>(b[0]) == 0xFF && static_cast<unsigned char>(b[1]) == 0xD8) {
    size_t i = 2;
    while (i + 9 < b.size()) {
      if (static_cast<unsigned char>(b[i]) != 0xFF) return false;
      const unsigned char m = static_cast<unsigned char>(b[i + 1]);
      if (m == 0xFF) {  // fill byte
        ++i;
        continue;
      }
      const unsigned len = be16(b, i + 2);
      if (m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC) {  // a start of frame
        h = be16(b, i + 5);
        w = be16(b, i + 7);
        return true;
      }
      if (len < 2) return false;
      i += 2 + len;
    }
  }
  return false;
}

}  // namespace

cv::Mat readImage(const std::string& path, int flags) {
  const std::string bytes = readFile(path);
  if (bytes.empty()) throw DataError(path, "", "empty file, not an image");
  if (bytes.size() >= 2 && static_cast<unsigned char>(bytes[0]) == 0xFF &&
      static_cast<unsigned char>(bytes[1]) == 0xD8) {
    // libjpeg "recovers" a truncated file with grey: refuse it instead.
    size_t end = bytes.size();
    while (end > 2 && bytes[end - 1] == '\0') --end;
    if (end < 4 || static_cast<unsigned char>(bytes[end - 2]) != 0xFF ||
        static_cast<unsigned char>(bytes[end - 1]) != 0xD9)
      throw DataError(path, "", "truncated JPEG (no end-of-image marker)");
  }
  unsigned long w = 0, h = 0;
  if (declaredSize(bytes, w, h)) {
    const double pixels = static_cast<double>(w) * static_cast<double>(h);
    if (w == 0 || h == 0) throw DataError(path, "", "the image declares a size of " + std::to_string(w) + "x" + std::to_string(h));
    if (pixels > static_cast<double>(maxImagePixels()))
      throw DataError(path, "", "the image declares " + std::to_string(w) + "x" + std::to_string(h) +
                                    " pixels, over the limit of " + std::to_string(maxImagePixels()) +
                                    " pixels; set CATAGEO_MAX_PIXELS to raise it");
  }
  cv::Mat img;
  try {
    img = cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8U, const_cast<char*>(bytes.data())), flags);
  } catch (const cv::Exception& e) {
    throw DataError(path, "", "cannot decode the image: " + e.err);
  }
  if (img.empty()) throw DataError(path, "", "not an image OpenCV can decode (or truncated)");
  return img;
}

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
