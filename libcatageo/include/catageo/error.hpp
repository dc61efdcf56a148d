// SPDX-License-Identifier: GPL-3.0-or-later
//
// The catageo::Error family. Critical errors throw; nothing returns an error
// code that can be ignored. Each exception says what was wrong and, where
// there is one, names the file and the field.
#pragma once

#include <catageo/export.hpp>

#include <stdexcept>
#include <string>

namespace catageo {

/// Base of every exception libcatageo throws.
class CATAGEO_EXPORT Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what);
};

/// A function argument is out of its documented range (a programming error).
class CATAGEO_EXPORT InvalidArgument : public Error {
 public:
  explicit InvalidArgument(const std::string& what);
};

/// Input data (an image, a mask, a calibration) is malformed or inconsistent.
/// `source()` names the file or argument, `field()` the offending field if any.
class CATAGEO_EXPORT DataError : public Error {
 public:
  DataError(std::string source, std::string field, const std::string& problem);
  const std::string& source() const noexcept { return source_; }
  const std::string& field() const noexcept { return field_; }

 private:
  std::string source_;
  std::string field_;
};

/// Input beyond a documented size limit (an image's pixels, a mesh's
/// vertices), refused before the memory is allocated. The message says how
/// to raise the limit; `limit()` is the limit that was exceeded.
class CATAGEO_EXPORT SizeLimitError : public DataError {
 public:
  SizeLimitError(std::string source, const std::string& problem, long long limit);
  long long limit() const noexcept { return limit_; }

 private:
  long long limit_;
};

/// A file could not be opened, read or written.
class CATAGEO_EXPORT IoError : public Error {
 public:
  enum class Operation { Read, Write };
  IoError(std::string path, Operation operation, const std::string& problem);
  const std::string& path() const noexcept { return path_; }
  Operation operation() const noexcept { return operation_; }

 private:
  std::string path_;
  Operation operation_;
};

}  // namespace catageo
