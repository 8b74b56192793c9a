#pragma once
//! \file progress.hpp
//! \brief A progress bar on stderr for work that takes more than a moment; silent when stderr is not
//! a terminal, so logs and pipes stay clean.

#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>

namespace grindforce::cli {

//! Counts units of work done out of a total and redraws one line: bar, count, label, time left.
class ProgressBar {
 public:
  //! A bar over `total` units; draws nothing unless stderr is a terminal.
  explicit ProgressBar(std::size_t total) : total_(total), enabled_(::isatty(STDERR_FILENO) == 1) {}
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;
  //! Clears the line.
  ~ProgressBar() {
    if (enabled_ && drawn_) fmt::print(stderr, "\r\033[K");
  }
  //! Announces the unit about to run.
  void start(const std::string& label) { draw(label); }
  //! Marks one more unit done.
  void advance() { ++done_; }

 private:
  void draw(const std::string& label) {
    if (!enabled_) return;
    // the estimate: the mean time per unit so far, times the units left
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin_).count();
    const std::string left = done_ > 0 ? fmt::format("{:.0f} s left", elapsed / static_cast<double>(done_) *
                                                                          static_cast<double>(total_ - done_))
                                       : std::string("estimating");
    constexpr std::size_t width = 30;
    const std::size_t filled = total_ > 0 ? width * done_ / total_ : width;
    fmt::print(stderr, "\r\033[K[{}{}] {}/{} {} ({})", std::string(filled, '#'), std::string(width - filled, '.'), done_,
               total_, label, left);
    std::fflush(stderr);
    drawn_ = true;
  }

  std::size_t total_;
  std::size_t done_{0};
  bool enabled_;
  bool drawn_{false};
  std::chrono::steady_clock::time_point begin_{std::chrono::steady_clock::now()};
};

}  // namespace grindforce::cli
