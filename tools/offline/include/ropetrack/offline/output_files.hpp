#pragma once
// The files the offline commands write (play, record, export, view): one place for the rules.
//
// - An output is never an input, nor another output: check_outputs() compares every output with
//   every input and every other output by device + inode (so through symlinks and hard links too),
//   for a `tum:` folder with every file inside it, and refuses naming both paths before anything
//   is opened for writing.
// - AtomicOutput: a file written to a temporary in the same folder (O_CREAT|O_EXCL|O_NOFOLLOW) and
//   renamed over the destination by commit(), so a failed or killed run never leaves a half file at
//   the destination nor clobbers a good one; every write, flush, sync and close is checked and an
//   error names the destination and the errno text.
// - Interrupts: SIGINT, SIGTERM and SIGHUP set a flag (sigaction, no work in the handler) that the
//   frame loops poll; the command finishes the current event, keeps what it wrote and exits
//   128 + the signal number.
#include <csignal>
#include <memory>
#include <ostream>
#include <streambuf>
#include <string>
#include <vector>

namespace ropetrack::wire {
class LcmLogWriter;
}

namespace ropetrack::offline {

/// ": <errno text>" after a failed write through an API that leaves the failing system call's
/// errno (std::ofstream, cv::imwrite: set errno to 0 before the call), else ": " + `fallback`.
std::string errno_suffix(const char* fallback = "unknown error (errno not set)");

/// A file or folder a command reads; `tree`: a folder whose every file is an input (tum:).
struct InputPath {
  std::string path;
  bool tree = false;
  std::string label;  ///< how the user named it (e.g. "lcmlog:R.lcmlog"), for messages
};

/// The files a source URI reads: lcmlog:F and oni:F -> F, tum:DIR -> DIR and everything in it;
/// cameras and synthetic scenes read no file.
std::vector<InputPath> source_inputs(const std::string& uri);

/// An output the command is about to write, as the user named it (e.g. "--out-log R.lcmlog").
struct OutputPath {
  std::string path;
  std::string label;
};

/// Throws std::runtime_error naming both paths when an output is the same file as an input (or
/// as a file inside an input folder, or is that folder) or as another output. Outputs that do not
/// exist yet are compared by their resolved location. An output that is a FIFO, socket or device
/// is refused by name (a FIFO without a reader would block the open with no message), and so is
/// "-" (a file named "-" is never what was meant, and standard output holds the summary).
void check_outputs(const std::vector<InputPath>& inputs, const std::vector<OutputPath>& outputs);

/// A file written to a temporary beside `path` and renamed into place by commit(); destroyed
/// without commit() the temporary is removed and `path` is untouched.
class AtomicOutput {
 public:
  explicit AtomicOutput(std::string path);
  ~AtomicOutput();
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;

  /// The temporary as a text stream (buffered; a failed write sets badbit, error() says why).
  std::ostream& open_text();
  /// The temporary as an LCM log; its messages name `path`.
  std::unique_ptr<wire::LcmLogWriter> open_log();
  /// Text: flush + fdatasync + close, checked; then (text or log, the log closed by the caller)
  /// the rename and a sync of the folder. Throws std::runtime_error naming `path` and the errno text.
  void commit();
  /// The first write error of the text stream ("cannot write to PATH: <errno text>"), or empty.
  std::string error() const;
  const std::string& path() const { return path_; }
  const std::string& temp_path() const { return temp_display_; }

 private:
  class FdBuf;
  int create_temp();
  std::string path_, dir_, name_, temp_name_, temp_display_;
  int dir_fd_ = -1;
  bool created_ = false, committed_ = false;
  std::unique_ptr<FdBuf> buf_;
  std::unique_ptr<std::ostream> stream_;
};

/// Installs the SIGINT / SIGTERM / SIGHUP handlers (no SA_RESTART: a blocking read or a pacing
/// sleep returns early) for its lifetime; the previous handlers come back on destruction.
class InterruptHandlers {
 public:
  InterruptHandlers();
  ~InterruptHandlers();
  InterruptHandlers(const InterruptHandlers&) = delete;
  InterruptHandlers& operator=(const InterruptHandlers&) = delete;

 private:
  struct sigaction old_[3];
};

/// The signal that asked the command to stop (0: none yet).
int interrupt_signal();
/// "SIGINT", "SIGTERM", "SIGHUP".
std::string signal_name(int sig);

}  // namespace ropetrack::offline
