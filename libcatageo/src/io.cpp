// SPDX-License-Identifier: GPL-3.0-or-later
#include <catageo/error.hpp>
#include <catageo/io.hpp>

#include "decode_guard.hpp"
#include "image_header.hpp"
#include "limits.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <climits>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <limits>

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

// "." + name + ".tmp-XXXXXX" beside the target, the name shortened so that
// the whole stays within the folder's NAME_MAX whatever the target's length.
std::string temporaryName(const std::string& path) {
  const std::string dir = directoryOf(path), base = baseName(path);
  const std::string suffix = ".tmp-XXXXXX";
  long name_max = ::pathconf(dir.c_str(), _PC_NAME_MAX);
  if (name_max <= 0) name_max = NAME_MAX;
  const size_t room = static_cast<size_t>(name_max) > suffix.size() + 1 ? name_max - suffix.size() - 1 : 0;
  return dir + "/." + base.substr(0, std::min(room, base.size())) + suffix;
}

const char* fileKind(mode_t mode) {
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISLNK(mode)) return "a symbolic link";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

std::string existsMessage() { return "exists (use --overwrite to replace it)"; }

// Refuses what may not be replaced: anything but a regular file, and a
// regular file without overwrite. Nothing there is fine.
void checkTarget(const std::string& path, bool overwrite) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) return;
  if (S_ISDIR(st.st_mode)) throw IoError(path, IoError::Operation::Write, "is a directory");
  if (!S_ISREG(st.st_mode))
    throw IoError(path, IoError::Operation::Write,
                  std::string("is ") + fileKind(st.st_mode) + ": only regular files are replaced");
  if (!overwrite) throw IoError(path, IoError::Operation::Write, existsMessage());
}

// rename() that fails with EEXIST rather than replace: renameat2's
// RENAME_NOREPLACE, or link() + unlink() where the file system lacks it.
int renameNoReplace(const char* from, const char* to) {
  if (::renameat2(AT_FDCWD, from, AT_FDCWD, to, RENAME_NOREPLACE) == 0) return 0;
  if (errno != EINVAL && errno != ENOSYS && errno != ENOTSUP) return -1;
  if (::link(from, to) != 0) return -1;
  ::unlink(from);
  return 0;
}

// An input file ("-" = stdin) read in pieces.
class InputFile {
 public:
  explicit InputFile(const std::string& path) : path_(path) {
    if (path == "-") {
      fd_ = 0;
      return;
    }
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) throw IoError(path, IoError::Operation::Read, "cannot open: " + sysError());
    struct stat st {};
    if (::fstat(fd_, &st) == 0 && S_ISDIR(st.st_mode)) {
      ::close(fd_);
      throw IoError(path, IoError::Operation::Read, "is a directory");
    }
  }
  ~InputFile() {
    if (fd_ > 0) ::close(fd_);
  }
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  // Reads until `bytes` holds `size` bytes or the file ends.
  void fill(std::string& bytes, size_t size) {
    while (!eof_ && bytes.size() < size) {
      const size_t old = bytes.size(), chunk = std::min<size_t>(size - old, size_t{1} << 20);
      bytes.resize(old + chunk);
      const ssize_t n = ::read(fd_, &bytes[old], chunk);
      bytes.resize(old + (n > 0 ? static_cast<size_t>(n) : 0));
      if (n < 0) {
        if (errno == EINTR) continue;
        throw IoError(path_, IoError::Operation::Read, "read failed: " + sysError());
      }
      if (n == 0) eof_ = true;
    }
  }
  bool eof() const { return eof_; }

 private:
  std::string path_;
  int fd_ = -1;
  bool eof_ = false;
};

std::string sizeText(size_t bytes) {
  if (bytes >= (size_t{1} << 20) && bytes % (size_t{1} << 20) == 0) return std::to_string(bytes >> 20) + " MiB";
  return std::to_string(bytes) + " bytes";
}

std::string sizeText(unsigned long w, unsigned long h) { return std::to_string(w) + "x" + std::to_string(h); }

// The most bytes an image file of w x h pixels is read to: its pixels at
// 32 bytes (four 64-bit channels) and 16 MiB of metadata, within what
// cv::imdecode takes.
size_t maxFileBytes(double pixels) {
  return static_cast<size_t>(std::min(pixels * 32.0 + 16.0 * (1 << 20), static_cast<double>(INT_MAX)));
}

// What the header's size must pass before anything is decoded.
void checkDeclaredSize(unsigned long w, unsigned long h, const std::string& name, cv::Size expected) {
  if (w == 0 || h == 0) throw DataError(name, "", "the image declares a size of " + sizeText(w, h));
  if (static_cast<double>(w) * static_cast<double>(h) > static_cast<double>(maxImagePixels()))
    detail::throwOverPixelLimit(name, "the image declares " + sizeText(w, h) + " pixels,");
  if (!expected.empty() && (w != static_cast<unsigned long>(expected.width) ||
                            h != static_cast<unsigned long>(expected.height)))
    throw DataError(name, "", "the image is " + sizeText(w, h) + " but the camera's images are " +
                                  sizeText(expected.width, expected.height));
}

[[noreturn]] void throwNotAnImage(const std::string& name) {
  throw DataError(name, "", "not an image in a format catageo reads (PNG, JPEG, TIFF, BMP, PNM, WebP)");
}

[[noreturn]] void throwMalformedHeader(const std::string& name, detail::ImageFormat format) {
  throw DataError(name, "", std::string("not an image OpenCV can decode: its ") + detail::formatName(format) +
                                " header is truncated or malformed");
}

cv::Mat decodeChecked(const std::string& bytes, const std::string& name, int flags, cv::Size expected) {
  using detail::ImageFormat;
  if (bytes.empty()) throw DataError(name, "", "empty file, not an image");
  const ImageFormat format = detail::sniffFormat(bytes);
  if (format == ImageFormat::Unknown) throwNotAnImage(name);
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
  if (detail::declaredSize(bytes, format, w, h) != detail::HeaderStatus::Size) throwMalformedHeader(name, format);
  checkDeclaredSize(w, h, name, expected);
  if (bytes.size() > static_cast<size_t>(std::numeric_limits<int>::max()))
    throw DataError(name, "", "the file is over 2 GiB");
  // Pixels as stored: an EXIF orientation would turn the image against its
  // calibration. (IMREAD_UNCHANGED never applies it.)
  const int read_flags = flags == cv::IMREAD_UNCHANGED ? flags : flags | cv::IMREAD_IGNORE_ORIENTATION;
  cv::Mat img;
  {
    // Should the decoder find more pixels than the header said, its buffer
    // is refused before it is allocated (decode_guard.hpp).
    const detail::DecodeGuard guard(maxImagePixels());
    int rows = 0, cols = 0;
    try {
      img = cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8U, const_cast<char*>(bytes.data())), read_flags);
    } catch (const detail::AllocationOverLimit&) {
    } catch (const cv::Exception& e) {
      throw DataError(name, "", "cannot decode the image: " + e.err);
    }
    if (guard.refused(rows, cols))
      detail::throwOverPixelLimit(name, "the decoder finds " + sizeText(cols, rows) + " pixels (the header declares " +
                                            sizeText(w, h) + "),");
  }
  if (img.empty()) throw DataError(name, "", "not an image OpenCV can decode (or truncated)");
  if (!expected.empty() && img.size() != expected)
    throw DataError(name, "", "the image is " + sizeText(img.cols, img.rows) + " but the camera's images are " +
                                  sizeText(expected.width, expected.height));
  return img;
}

// Reads no more of an image file than its header allows (see readImage).
std::string readImageBytes(const std::string& path, cv::Size expected) {
  using detail::HeaderStatus;
  InputFile in(path);
  std::string bytes;
  in.fill(bytes, size_t{64} << 10);
  if (bytes.empty()) throw DataError(path, "", "empty file, not an image");
  const detail::ImageFormat format = detail::sniffFormat(bytes);
  if (format == detail::ImageFormat::Unknown) throwNotAnImage(path);
  const size_t search = detail::headerSearchBytes(format, maxFileBytes(static_cast<double>(maxImagePixels())));
  unsigned long w = 0, h = 0;
  HeaderStatus status;
  while ((status = detail::declaredSize(bytes, format, w, h)) == HeaderStatus::NeedMore && !in.eof() &&
         bytes.size() < search)
    in.fill(bytes, std::min(2 * bytes.size(), search));
  if (status == HeaderStatus::NeedMore && !in.eof())
    throw DataError(path, "", std::string("not an image OpenCV can decode: no ") + detail::formatName(format) +
                                  " image size in its first " + sizeText(search));
  if (status != HeaderStatus::Size) throwMalformedHeader(path, format);
  checkDeclaredSize(w, h, path, expected);
  const size_t most = maxFileBytes(static_cast<double>(w) * static_cast<double>(h));
  in.fill(bytes, most + 1);
  if (bytes.size() > most)
    throw DataError(path, "", "the file is larger than a " + sizeText(w, h) + " image can be (over " +
                                  sizeText(most) + ")");
  return bytes;
}

cv::Mat maskOf(const cv::Mat& m, const std::string& path) {
  if (m.depth() != CV_8U)
    throw DataError(path, "", "a mask must be an 8-bit image (255 = free), got a deeper one");
  if (m.channels() == 1) return m;
  // Grey stored as colour (as renderers write it) is a mask; colour is not.
  std::vector<cv::Mat> c;
  cv::split(m, c);
  if (c.size() >= 3 && cv::countNonZero(c[0] != c[1]) == 0 && cv::countNonZero(c[0] != c[2]) == 0) return c[0];
  throw DataError(path, "", "a mask must be a grey 8-bit image (255 = free), got a colour image");
}

const char* depthName(int depth) {
  switch (depth) {
    case CV_8U: return "8-bit";
    case CV_8S: return "8-bit signed";
    case CV_16U: return "16-bit";
    case CV_16S: return "16-bit signed";
    case CV_32S: return "32-bit integer";
    case CV_32F: return "32-bit float";
    case CV_64F: return "64-bit float";
    default: return "other";
  }
}

// Whether the format keeps an image of this type's values: a 1x1 image of a
// value that needs the depth survives encoding and decoding exactly.
// (Every format takes 8 bits; lossy ones approximately.) Returns the depth
// that comes back.
int depthKept(const std::string& ext, int type) {
  const int depth = CV_MAT_DEPTH(type);
  if (depth == CV_8U) return depth;
  const double value = depth == CV_16U ? 300.0 : depth == CV_16S ? -300.0 : depth == CV_32S ? 70000.0
                       : depth == CV_32F ? 0.5 : depth == CV_64F ? 0.1 : 1.0;
  const cv::Mat probe(1, 1, type, cv::Scalar::all(value));
  std::vector<uchar> buffer;
  if (!cv::imencode(ext, probe, buffer)) return -1;
  const cv::Mat back = cv::imdecode(buffer, cv::IMREAD_UNCHANGED);
  if (back.empty()) return -1;
  if (back.depth() != depth) return back.depth();
  cv::Mat d;
  back.convertTo(d, CV_64F);
  return d.at<double>(0) == value ? depth : -1;
}

}  // namespace

AtomicFile::AtomicFile(const std::string& path, bool overwrite) : path_(path), overwrite_(overwrite) {
  if (path.empty()) throw IoError(path, IoError::Operation::Write, "empty output path");
  checkTarget(path, overwrite);
  // The temporary file sits beside the target so that rename() is atomic.
  tmp_ = temporaryName(path);
  fd_ = ::mkstemp(tmp_.data());
  if (fd_ < 0) throw IoError(path, IoError::Operation::Write, "cannot create a file in its directory: " + sysError());
  slot_ = registerPending(tmp_);
}

AtomicFile::~AtomicFile() { discard(); }

void AtomicFile::discard() noexcept {
  if (tmp_.empty()) return;
  if (fd_ >= 0) ::close(fd_);
  ::unlink(tmp_.c_str());
  unregisterPending(slot_);
  fd_ = -1;
  tmp_.clear();
}

void AtomicFile::write(const std::string& data) {
  if (tmp_.empty()) throw IoError(path_, IoError::Operation::Write, "already written");
  const char* p = data.data();
  size_t left = data.size();
  while (left > 0) {
    const ssize_t n = ::write(fd_, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string why = sysError();
      discard();
      throw IoError(path_, IoError::Operation::Write, "write failed: " + why);
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
}

void AtomicFile::commit() {
  if (tmp_.empty()) throw IoError(path_, IoError::Operation::Write, "already written");
  auto fail = [&](const std::string& what) {
    const std::string why = sysError();
    discard();
    throw IoError(path_, IoError::Operation::Write, what + why);
  };
  // mkstemp creates 0600; give the file the usual permissions.
  ::fchmod(fd_, 0666 & ~processUmask());
  if (::fsync(fd_) != 0) fail("write failed: ");
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) fail("write failed: ");
  if (overwrite_) {
    try {
      checkTarget(path_, true);  // what appeared since the constructor
    } catch (...) {
      discard();
      throw;
    }
    if (::rename(tmp_.c_str(), path_.c_str()) != 0) fail("cannot replace: ");
  } else if (renameNoReplace(tmp_.c_str(), path_.c_str()) != 0) {
    if (errno != EEXIST) fail("cannot create: ");
    discard();
    checkTarget(path_, false);  // says what is there
    throw IoError(path_, IoError::Operation::Write, existsMessage());
  }
  unregisterPending(slot_);
  tmp_.clear();
}

void writeFileAtomically(const std::string& path, const std::string& content, bool overwrite) {
  AtomicFile file(path, overwrite);
  file.write(content);
  file.commit();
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
  InputFile in(path);
  std::string bytes;
  while (!in.eof()) in.fill(bytes, bytes.size() + (size_t{1} << 20));
  return bytes;
}

std::string detail::readBounded(const std::string& path, size_t max_bytes, const std::string& what) {
  InputFile in(path);
  std::string bytes;
  in.fill(bytes, max_bytes + 1);
  if (bytes.size() > max_bytes) throw DataError(path, "", "larger than " + sizeText(max_bytes) + " (" + what + ")");
  return bytes;
}

long long detail::positiveFromEnvironment(const char* name, long long fallback) {
  const char* env = std::getenv(name);
  if (!env || !*env) return fallback;
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(env, &end, 10);
  const bool digits = std::all_of(env, env + std::strlen(env), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); });
  if (!digits || errno == ERANGE || v <= 0)
    throw InvalidArgument(std::string(name) + "=" + env + ": must be a positive integer");
  return v;
}

long long maxImagePixels() { return detail::positiveFromEnvironment("CATAGEO_MAX_PIXELS", 64LL * 1024 * 1024); }

void detail::throwOverPixelLimit(const std::string& source, const std::string& subject) {
  throw SizeLimitError(source, subject + " over the limit of " + std::to_string(maxImagePixels()) +
                                   " pixels; set CATAGEO_MAX_PIXELS to raise it",
                       maxImagePixels());
}

cv::Mat decodeImage(const std::string& bytes, const std::string& name, int flags) {
  return decodeChecked(bytes, name, flags, cv::Size());
}

cv::Mat readImage(const std::string& path, int flags) { return readImage(path, flags, cv::Size()); }

cv::Mat readImage(const std::string& path, int flags, cv::Size expected) {
  return decodeChecked(readImageBytes(path, expected), path, flags, expected);
}

bool isImageFile(const std::string& path) {
  try {
    InputFile in(path);
    std::string bytes;
    in.fill(bytes, 16);
    return detail::sniffFormat(bytes) != detail::ImageFormat::Unknown;
  } catch (const IoError&) {
    return false;
  }
}

cv::Mat readMask(const std::string& path) { return maskOf(readImage(path, cv::IMREAD_UNCHANGED), path); }

cv::Mat readMask(const std::string& path, cv::Size expected) {
  return maskOf(readImage(path, cv::IMREAD_UNCHANGED, expected), path);
}

namespace {

// The format's extension: `format`, or the path's.
std::string imageExtension(const std::string& path, const std::string& format) {
  if (!format.empty()) return format;
  const auto dot = path.find_last_of('.');
  const auto slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash))
    throw InvalidArgument(path + ": no file extension to choose an image format from");
  return path.substr(dot);
}

void checkKeepsType(const std::string& path, const std::string& ext, int type) {
  int kept = -1;
  try {
    kept = depthKept(ext, type);
  } catch (const cv::Exception& e) {
    throw InvalidArgument(path + ": cannot encode as " + ext + ": " + e.err);
  }
  const int depth = CV_MAT_DEPTH(type);
  if (kept != depth)
    throw InvalidArgument(path + ": " + ext + " cannot keep the values of a " + depthName(depth) + " image" +
                          (kept >= 0 ? std::string(" (they would become ") + depthName(kept) + ")" : "") +
                          (depth == CV_32F || depth == CV_64F ? ": write a .tiff" : ""));
}

}  // namespace

void checkImageOutput(const std::string& path, int type, bool overwrite, const std::string& format) {
  checkKeepsType(path, imageExtension(path, format), type);
  if (path != "-") {
    if (path.empty()) throw IoError(path, IoError::Operation::Write, "empty output path");
    checkTarget(path, overwrite);
  }
}

void writeImage(const std::string& path, const cv::Mat& image, bool overwrite, const std::string& format) {
  const std::string ext = imageExtension(path, format);
  checkKeepsType(path, ext, image.type());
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
    if (!std::cout) throw IoError("stdout", IoError::Operation::Write, "write failed");
    return;
  }
  writeFileAtomically(path, bytes, overwrite);
}

}  // namespace catageo
