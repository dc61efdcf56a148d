// SPDX-License-Identifier: GPL-3.0-or-later
//
// The message of the exception a call must throw (a test failure when it
// throws nothing).
#pragma once

#include <catageo/error.hpp>

#include <gtest/gtest.h>

#include <functional>
#include <string>

namespace catageo::test {

template <class E = catageo::Error>
std::string messageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted";
  return "";
}

}  // namespace catageo::test
