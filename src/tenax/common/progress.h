#pragma once
// A one-line progress display for long runs, on stderr. On a terminal the line is redrawn in
// place; otherwise (CI, a pipe) a full line is printed at most every `interval_s` seconds.

#include <chrono>
#include <string>

namespace tenax {

class ProgressLine {
 public:
  explicit ProgressLine(std::string label, double interval_s = 2.0);
  ~ProgressLine();
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  // Shows `text` after the label if the interval has passed since the last update (always on a
  // terminal, at most 10 times a second).
  void Update(const std::string& text);
  // Ends the line (prints a newline on a terminal).
  void Finish(const std::string& text);

 private:
  std::string label_;
  double interval_s_;
  bool tty_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace tenax
