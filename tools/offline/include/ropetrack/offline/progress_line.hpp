#pragma once
// The progress line of the offline commands (play, view, export, accuracy): one line on a
// terminal, redrawn in place. Each redraw is "\r", the text cut to the terminal's width less one
// column (a wrapped line could not be redrawn in place), then "erase to the end of the line"
// (ECMA-48 EL, "\x1b[K"), so a shorter text leaves nothing of a longer one ("TRACKING" after
// "CAPTURING_BACKGROUND" used to leave "TRACKING   KGROUND"). Not a terminal: nothing is written.
#include <chrono>
#include <mutex>
#include <string>

namespace ropetrack::offline {

class ProgressLine {
 public:
  /// On when `enabled` and `fd` is a terminal; its width is read once, here (80 if unknown).
  explicit ProgressLine(bool enabled, int fd = 2);
  ~ProgressLine();
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  bool on() const { return on_; }
  /// Redraws the line with `text`, at most every 100 ms unless `now` (the last update of a run).
  /// Safe to call from several threads (accuracy's jobs).
  void update(const std::string& text, bool now = false);
  /// Erases the line, so that another message can be written on a clean line; the next update()
  /// draws it again.
  void clear();
  /// Ends the line with a newline, leaving the last text on screen (also done by the destructor).
  void finish();

  /// What one redraw writes for `text` on a terminal of `columns` columns.
  static std::string render(const std::string& text, int columns);

 private:
  void write_locked(const std::string& bytes);
  bool on_ = false;
  int fd_ = 2;
  int columns_ = 80;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point last_{};
  std::mutex mutex_;
};

}  // namespace ropetrack::offline
