// SPDX-License-Identifier: GPL-3.0-or-later
#include <catageo/error.hpp>

#include <utility>

namespace catageo {
namespace {

std::string describe(const std::string& source, const std::string& field,
                     const std::string& problem) {
  std::string s = source;
  if (!field.empty()) s += (s.empty() ? "" : ": ") + std::string("field '") + field + "'";
  return s.empty() ? problem : s + ": " + problem;
}

}  // namespace

Error::Error(const std::string& what) : std::runtime_error(what) {}

InvalidArgument::InvalidArgument(const std::string& what) : Error(what) {}

DataError::DataError(std::string source, std::string field, const std::string& problem)
    : Error(describe(source, field, problem)),
      source_(std::move(source)),
      field_(std::move(field)) {}

SizeLimitError::SizeLimitError(std::string source, const std::string& problem, long long limit)
    : DataError(std::move(source), "", problem), limit_(limit) {}

IoError::IoError(std::string path, Operation operation, const std::string& problem)
    : Error(describe(path, "", problem)), path_(std::move(path)), operation_(operation) {}

}  // namespace catageo
