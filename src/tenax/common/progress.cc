#include "tenax/common/progress.h"

#include <unistd.h>

#include <cstdio>

namespace tenax {

ProgressLine::ProgressLine(std::string label, double interval_s)
    : label_(std::move(label)), interval_s_(interval_s), tty_(::isatty(STDERR_FILENO) == 1) {}

ProgressLine::~ProgressLine() {
  if (tty_ && !finished_ && last_ != std::chrono::steady_clock::time_point{}) std::fputc('\n', stderr);
}

void ProgressLine::Update(const std::string& text) {
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  if (last_ != std::chrono::steady_clock::time_point{} && since < (tty_ ? 0.1 : interval_s_)) return;
  last_ = now;
  if (tty_) {
    std::fprintf(stderr, "\r[%s] %s\033[K", label_.c_str(), text.c_str());
  } else {
    std::fprintf(stderr, "[%s] %s\n", label_.c_str(), text.c_str());
  }
  std::fflush(stderr);
}

void ProgressLine::Finish(const std::string& text) {
  finished_ = true;
  std::fprintf(stderr, tty_ ? "\r[%s] %s\033[K\n" : "[%s] %s\n", label_.c_str(), text.c_str());
  std::fflush(stderr);
}

}  // namespace tenax
