// SPDX-License-Identifier: GPL-3.0-or-later
#include <catageo/error.hpp>
#include <catageo/io.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cerrno>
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
  const char* p = content.data();
  size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string why = sysError();
      ::close(fd);
      ::unlink(tmp.c_str());
      throw IoError(path, IoError::Operation::Write, "write failed: " + why);
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
  // mkstemp creates 0600; give the file the usual permissions.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(fd, 0666 & ~mask);
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const std::string why = sysError();
    ::unlink(tmp.c_str());
    throw IoError(path, IoError::Operation::Write, "write failed: " + why);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = sysError();
    ::unlink(tmp.c_str());
    throw IoError(path, IoError::Operation::Write, "cannot replace: " + why);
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

cv::Mat readImage(const std::string& path, int flags) {
  const std::string bytes = readFile(path);
  if (bytes.empty()) throw DataError(path, "", "empty file, not an image");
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
