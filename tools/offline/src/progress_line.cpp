#include "ropetrack/offline/progress_line.hpp"

#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>

namespace ropetrack::offline {

ProgressLine::ProgressLine(bool enabled, int fd) : on_(enabled && ::isatty(fd) == 1), fd_(fd) {
  winsize size{};
  if (on_ && ::ioctl(fd, TIOCGWINSZ, &size) == 0 && size.ws_col > 1) columns_ = size.ws_col;
}

ProgressLine::~ProgressLine() { finish(); }

std::string ProgressLine::render(const std::string& text, int columns) {
  std::string line = text.substr(0, static_cast<size_t>(columns > 1 ? columns - 1 : 1));
  // Cut on a character, not inside a UTF-8 sequence (URIs may hold any byte).
  while (!line.empty() && line.size() < text.size() && (static_cast<unsigned char>(text[line.size()]) & 0xC0) == 0x80)
    line.pop_back();
  return "\r" + line + "\x1b[K";
}

void ProgressLine::write_locked(const std::string& bytes) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {  // a terminal gone away: the run goes on without its progress line
      on_ = false;
      return;
    }
    done += static_cast<size_t>(n);
  }
}

void ProgressLine::update(const std::string& text, bool now) {
  if (!on_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  const auto t = std::chrono::steady_clock::now();
  if (!now && drawn_ && t - last_ < std::chrono::milliseconds(100)) return;
  last_ = t;
  drawn_ = true;
  write_locked(render(text, columns_));
}

void ProgressLine::clear() {
  if (!on_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (!drawn_) return;
  write_locked("\r\x1b[K");
  drawn_ = false;
}

void ProgressLine::finish() {
  if (!on_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (drawn_) write_locked("\n");
  drawn_ = false;
}

}  // namespace ropetrack::offline
