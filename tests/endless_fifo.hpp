// SPDX-License-Identifier: GPL-3.0-or-later
//
// A FIFO that feeds a reader `head` and then zeros without end, and counts
// what the reader took: how a test sees that a read stops at its bound
// (as on /dev/zero or /dev/urandom) without timing anything.
#pragma once

#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <string>
#include <thread>

namespace catageo::test {

class EndlessFifo {
 public:
  EndlessFifo(std::string path, std::string head) : path_(std::move(path)) {
    std::signal(SIGPIPE, SIG_IGN);  // a closed reader gives EPIPE, not a signal
    ::unlink(path_.c_str());
    if (::mkfifo(path_.c_str(), 0600) != 0) ADD_FAILURE() << "mkfifo " << path_;
    writer_ = std::thread([this, head = std::move(head)] { feed(head); });
  }
  ~EndlessFifo() {
    if (writer_.joinable()) writer_.join();
    ::unlink(path_.c_str());
  }
  EndlessFifo(const EndlessFifo&) = delete;
  EndlessFifo& operator=(const EndlessFifo&) = delete;

  /// Waits for the reader to close its end; the bytes it read, plus at most
  /// what the pipe held (kPipeSlack).
  size_t written() {
    writer_.join();
    return written_;
  }
  static constexpr size_t kPipeSlack = size_t{1} << 20;

 private:
  void feed(const std::string& head) {
    // Open without blocking for ever if no reader comes (a test bug).
    int fd = -1;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while ((fd = ::open(path_.c_str(), O_WRONLY | O_NONBLOCK)) < 0 && errno == ENXIO &&
           std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    if (fd < 0) return;
    ::fcntl(fd, F_SETFL, 0);  // blocking writes from now on
    const std::string zeros(size_t{1} << 16, '\0');
    std::string chunk = head.empty() ? zeros : head;
    while (written_ < (size_t{8} << 30)) {
      const ssize_t n = ::write(fd, chunk.data(), chunk.size());
      if (n <= 0) break;  // EPIPE: the reader is gone
      written_ += static_cast<size_t>(n);
      chunk = chunk.substr(static_cast<size_t>(n));
      if (chunk.empty()) chunk = zeros;
    }
    ::close(fd);
  }

  std::string path_;
  std::thread writer_;
  std::atomic<size_t> written_{0};
};

}  // namespace catageo::test
