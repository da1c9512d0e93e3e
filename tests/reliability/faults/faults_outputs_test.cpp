// The files the offline commands write, under faults (reliability issue, "Outputs"): an output
// that is an input (or the other output) is refused with the input untouched; outputs go to a
// temporary renamed into place, so a killed run leaves the old file as it was; `record` refuses an
// existing file and a file another recording holds; a full disk at the final flush is an error
// naming the file and errno; SIGINT / SIGTERM / SIGHUP keep what was written and exit 128 + sig.
#include <catch2/catch.hpp>

#include <sys/stat.h>

#include <thread>

#include "faults_util.hpp"
#include "ropetrack/driver/lcmlog_source.hpp"
#include "ropetrack/rope_state_t.hpp"
#include "ropetrack/wire/lcm_log.hpp"

using namespace std::chrono_literals;
using faults_test::StderrPipe;
using svc_test::Child;
namespace fs = std::filesystem;

namespace {

struct Run {
  int status = -1;  ///< wait status
  std::string out, err;
};

Run run(const std::vector<std::string>& argv, const fs::path& dir, std::chrono::milliseconds timeout = 60s) {
  Child child(argv, {}, dir / "out", dir / "err");
  const auto status = child.wait_exit(timeout);
  REQUIRE(status);
  return {*status, svc_test::read_text(dir / "out"), svc_test::read_text(dir / "err")};
}

std::string bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A small real recording (rgbd frames) at `path`.
void make_recording(const fs::path& path, const fs::path& dir) {
  const Run r = run(
      {svc_test::ropetrack_path(), "record", "--source", "synthetic:static", "--frames", "3", "--out", path.string()},
      dir);
  INFO(r.err);
  REQUIRE(svc_test::exit_code(r.status) == 0);
  REQUIRE(fs::file_size(path) > 1000);
}

/// The temporary `.NAME.*.tmp` beside `dest`, or empty.
fs::path temp_of(const fs::path& dest) {
  std::string prefix = ".";
  prefix += dest.filename().string();
  prefix += '.';
  for (const auto& e : fs::directory_iterator(dest.parent_path())) {
    const std::string n = e.path().filename().string();
    if (n.rfind(prefix, 0) == 0 && e.path().extension() == ".tmp") return e.path();
  }
  return {};
}
uintmax_t temp_size(const fs::path& dest) {
  const fs::path t = temp_of(dest);
  std::error_code ec;
  const uintmax_t n = t.empty() ? 0 : fs::file_size(t, ec);
  return ec ? 0 : n;
}

/// Waits (polling, 30 s at most) until `done()`: the child's output has grown.
bool wait_until(const std::function<bool()>& done) {
  const auto deadline = svc_test::Clock::now() + 30s;
  while (svc_test::Clock::now() < deadline) {
    if (done()) return true;
    std::this_thread::sleep_for(5ms);
  }
  return false;
}

struct LogCheck {
  int64_t corrupt = -1;
  int64_t rope_states = 0;
  int64_t events = 0;
};
LogCheck check_log(const fs::path& path, const std::string& channel) {
  std::ifstream in(path, std::ios::binary);
  ropetrack::wire::LcmLogReader reader(in, path.string());
  LogCheck c;
  ropetrack::wire::LcmLogEvent e;
  while (reader.next(e)) {
    ++c.events;
    if (e.channel == channel) ++c.rope_states;
  }
  c.corrupt = reader.corrupt_regions();
  return c;
}

}  // namespace

TEST_CASE("outputs: an output that is an input or the other output is refused, naming both, the input untouched",
          "[faults]") {
  const auto dir = svc_test::make_temp_dir("outsame");
  const std::string rt = svc_test::ropetrack_path();
  const fs::path rec = dir / "R.lcmlog";
  make_recording(rec, dir);
  const std::string good = bytes_of(rec);
  fs::create_symlink(rec, dir / "link.lcmlog");
  fs::create_hard_link(rec, dir / "hard.lcmlog");
  // A tum: folder (its files are the input).
  const fs::path tum = dir / "scene";
  REQUIRE(svc_test::exit_code(run({rt, "synth", "static", tum.string(), "--frames", "2"}, dir).status) == 0);
  const std::string rgb_txt = bytes_of(tum / "rgb.txt");
  const std::string X = (dir / "X").string();
  struct Case {
    std::string what;
    std::vector<std::string> argv;
    std::vector<std::string> named;  ///< both paths
  };
  const std::vector<Case> cases = {
      {"play --out-log = the lcmlog: input",
       {rt, "play", "--quiet", "--source", "lcmlog:" + rec.string(), "--out-log", rec.string()},
       {"--out-log", rec.string() + ")", "lcmlog:" + rec.string()}},
      {"play --out-track = the input through a symlink",
       {rt, "play", "--quiet", "--source", "lcmlog:" + rec.string(), "--out-track", (dir / "link.lcmlog").string()},
       {(dir / "link.lcmlog").string(), rec.string()}},
      {"play --out-log = a hard link of the input",
       {rt, "play", "--quiet", "--source", "lcmlog:" + (dir / "link.lcmlog").string(), "--out-log",
        (dir / "hard.lcmlog").string()},
       {(dir / "hard.lcmlog").string(), (dir / "link.lcmlog").string()}},
      {"export L --track L", {rt, "export", rec.string(), "--track", rec.string()}, {"--track", rec.string()}},
      {"export L --csv = L via symlink",
       {rt, "export", rec.string(), "--csv", (dir / "link.lcmlog").string()},
       {(dir / "link.lcmlog").string(), rec.string()}},
      {"play --out-track X --out-log X",
       {rt, "play", "--quiet", "--source", "synthetic:static", "--max-frames", "3", "--out-track", X, "--out-log", X},
       {"--out-track (" + X + ")", "--out-log (" + X + ")"}},
      {"play --source tum:D --out-track D/rgb.txt",
       {rt, "play", "--quiet", "--source", "tum:" + tum.string(), "--out-track", (tum / "rgb.txt").string()},
       {(tum / "rgb.txt").string(), "tum:" + tum.string()}},
      {"record --source lcmlog:R --out R --force",
       {rt, "record", "--source", "lcmlog:" + rec.string(), "--out", rec.string(), "--force"},
       {"--out", rec.string()}},
      {"view --log L --out L",
       {rt, "view", "--source", "lcmlog:" + rec.string(), "--log", rec.string(), "--out",
        (dir / "hard.lcmlog").string()},
       {(dir / "hard.lcmlog").string(), rec.string()}},
  };
  for (const Case& c : cases) {
    INFO(c.what);
    const Run r = run(c.argv, dir);
    INFO("stderr: " << r.err);
    CHECK(WIFEXITED(r.status));
    CHECK(svc_test::exit_code(r.status) == 1);
    CHECK_THAT(r.err, Catch::Contains("is the same file as"));
    for (const auto& name : c.named) CHECK_THAT(r.err, Catch::Contains(name));
    CHECK(bytes_of(rec) == good);  // the input untouched
    CHECK(bytes_of(tum / "rgb.txt") == rgb_txt);
    CHECK_FALSE(fs::exists(X));
  }
  fs::remove_all(dir);
}

TEST_CASE("outputs: a FIFO as an output is refused at once by name and left a FIFO", "[faults]") {
  // Without a reader, opening a FIFO for writing blocks with no message (register, soak); play's
  // temporary-and-rename would replace the FIFO by a file. Every command refuses it, naming it.
  const auto dir = svc_test::make_temp_dir("outfifo");
  const std::string rt = svc_test::ropetrack_path();
  const fs::path fifo = dir / "pipe";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  std::ofstream(dir / "cloud.xyz") << "0 0 0.8\n0.1 0 0.8\n0.2 0 0.8\n0.3 0 0.8\n0.4 0 0.8\n";
  const fs::path rec = dir / "R.lcmlog";
  make_recording(rec, dir);
  const std::vector<std::vector<std::string>> cases = {
      {rt, "play", "--quiet", "--source", "synthetic:static", "--max-frames", "2", "--out-track", fifo.string()},
      {rt, "play", "--quiet", "--source", "synthetic:static", "--max-frames", "2", "--out-log", fifo.string()},
      {rt, "register", "--cloud", (dir / "cloud.xyz").string(), "--num-nodes", "4", "--output", fifo.string()},
      {rt, "soak", "--frames", "2", "--warmup", "1", "--sample-every", "1", "--csv", fifo.string()},
      {rt, "export", rec.string(), "--track", fifo.string()},
      {rt, "record", "--source", "synthetic:static", "--frames", "2", "--out", fifo.string(), "--force", "--format",
       "lcmlog"},
  };
  for (const auto& argv : cases) {
    INFO(argv[1] << " " << argv.back());
    const Run r = run(argv, dir, 20s);  // a blocked open would run into this timeout
    INFO("stderr: " << r.err);
    CHECK(svc_test::exit_code(r.status) == 1);
    CHECK_THAT(r.err, Catch::Contains(fifo.string() + ") is a FIFO: refused, nothing was written"));
    struct stat st {};
    REQUIRE(::stat(fifo.c_str(), &st) == 0);
    CHECK(S_ISFIFO(st.st_mode));
  }
  // The daemon's file:// log: refused as a config error (78), not an open that blocks.
  std::ofstream(dir / "c.yaml") << "daemon:\n  source: synthetic:static\n";
  const Run d = run({svc_test::ropetrackd_path(), "--config", (dir / "c.yaml").string(), "--lcm-url",
                     "file://" + fifo.string() + "?mode=w"},
                    dir, 20s);
  INFO("stderr: " << d.err);
  CHECK(svc_test::exit_code(d.status) == 78);
  CHECK_THAT(d.err, Catch::Contains(fifo.string() + " is a FIFO: refused"));
  fs::remove_all(dir);
}

TEST_CASE("outputs: a killed play leaves the old outputs intact, and record refuses an existing or locked --out",
          "[faults]") {
  const auto dir = svc_test::make_temp_dir("outatomic");
  const std::string rt = svc_test::ropetrack_path();
  const fs::path log = dir / "L.lcmlog", track = dir / "T.txt";
  make_recording(log, dir);
  std::ofstream(track) << "# a good track\n1.0 0 0 0.8\n";
  const std::string good_log = bytes_of(log), good_track = bytes_of(track);
  {
    Child play({rt, "play", "--quiet", "--realtime", "--source", "synthetic:static", "--out-log", log.string(),
                "--out-track", track.string()},
               {}, dir / "out", dir / "err");
    // Until the run has written some of its log (to the temporary, or, without it, to L itself).
    REQUIRE(wait_until([&] { return temp_size(log) > 0 || bytes_of(log) != good_log; }));
    play.signal(SIGKILL);
    REQUIRE(play.wait_exit(10s));
  }
  CHECK(bytes_of(log) == good_log);
  CHECK(bytes_of(track) == good_track);

  // record: an existing file is refused without --force; a file another recording holds always.
  const fs::path s = dir / "S.lcmlog";
  StderrPipe err(dir / "err.fifo");
  Child first({rt, "record", "--source", "synthetic:static", "--realtime", "--out", s.string()}, {}, dir / "first.out",
              err.path());
  REQUIRE(err.wait_for("recording synthetic:static", 30s));
  const Run second = run({rt, "record", "--source", "synthetic:static", "--frames", "2", "--out", s.string()}, dir);
  INFO(second.err);
  CHECK(svc_test::exit_code(second.status) == 1);
  CHECK_THAT(second.err, Catch::Contains("cannot create " + s.string() + ": the file already exists"));
  CHECK_THAT(second.err, Catch::Contains("--force"));
  const Run forced =
      run({rt, "record", "--source", "synthetic:static", "--frames", "2", "--force", "--out", s.string()}, dir);
  INFO(forced.err);
  CHECK(svc_test::exit_code(forced.status) == 1);
  CHECK_THAT(forced.err, Catch::Contains(s.string() + ": it is being written by another process"));
  first.signal(SIGINT);
  const auto status = first.wait_exit(10s);
  REQUIRE(status);
  err.drain(2s);
  INFO(err.text());
  CHECK(svc_test::exit_code(*status) == 130);
  CHECK(check_log(s, "ROPETRACK_FRAME").corrupt == 0);
  // --force on a file nobody holds: overwritten.
  const Run again =
      run({rt, "record", "--source", "synthetic:static", "--frames", "2", "--force", "--out", s.string()}, dir);
  CHECK(svc_test::exit_code(again.status) == 0);
  CHECK(check_log(s, "ROPETRACK_FRAME").rope_states == 2);
  fs::remove_all(dir);
}

TEST_CASE("outputs: a disk full at the final flush of --out-track / --out-log fails naming the file and errno",
          "[faults]") {
  const auto dir = svc_test::make_temp_dir("outfull");
  const fs::path mnt = dir / "mnt";
  fs::create_directory(mnt);
  std::string output;
  if (!faults_test::private_tmpfs_available(mnt, &output)) {
    WARN("cannot mount a tmpfs in a private mount namespace here (" << output << "); skipped for that reason only");
    fs::remove_all(dir);
    return;
  }
  // 16 KiB with 12 KiB filled: one page free. Twelve frames (ten background, two states of ~3.2 KB) fit a stdio
  // buffer, so they reach the disk only at the final flush.
  const std::string rt = svc_test::ropetrack_path();
  const std::string t = (mnt / "t.txt").string(), l = (mnt / "l.lcmlog").string();
  const std::string script = "mount -t tmpfs -o size=16k tmpfs " + mnt.string() + " && head -c 12288 /dev/zero > " +
                             (mnt / "filler").string() + " && { " + rt +
                             " play --quiet --source synthetic:static --max-frames 12 --out-track " + t +
                             "; echo track-status=$?; " + rt +
                             " play --quiet --source synthetic:static --max-frames 12 --out-log " + l +
                             "; echo log-status=$?; ls -a " + mnt.string() + "; }";
  const Run r = run({"/usr/bin/unshare", "-m", "--propagation", "private", "sh", "-c", script}, dir);
  INFO(r.out << r.err);
  CHECK_THAT(r.out, Catch::Contains("track-status=1"));
  CHECK_THAT(r.err, Catch::Contains("ropetrack play: error: cannot write to " + t + ": No space left on device"));
  CHECK_THAT(r.out, Catch::Contains("log-status=1"));
  CHECK_THAT(r.err, Catch::Contains("ropetrack play: error: cannot write to " + l + ": No space left on device"));
  // Neither a half file nor a temporary is left on the full disk.
  CHECK_THAT(r.out, !Catch::Contains("t.txt"));
  CHECK_THAT(r.out, !Catch::Contains("l.lcmlog"));
  fs::remove_all(dir);
}

TEST_CASE("outputs: SIGINT, SIGTERM and SIGHUP stop play and record after the current frame with the output kept",
          "[faults]") {
  const std::string rt = svc_test::ropetrack_path();
  for (const int sig : {SIGINT, SIGTERM, SIGHUP}) {
    const std::string name = sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "SIGHUP";
    INFO(name);
    const auto dir = svc_test::make_temp_dir("outsig");
    const fs::path log = dir / "L.lcmlog", track = dir / "T.txt";
    {
      StderrPipe err(dir / "err.fifo");
      Child play({rt, "play", "--quiet", "--realtime", "--source", "synthetic:static", "--out-log", log.string(),
                  "--out-track", track.string()},
                 {}, dir / "out", err.path());
      // A few states in (read from the log's temporary; without one, from the log itself).
      REQUIRE(wait_until([&] {
        const fs::path t = fs::exists(log) ? log : temp_of(log);
        return !t.empty() && check_log(t, "ROPETRACK_ROPE_STATE").rope_states >= 2;
      }));
      play.signal(sig);
      const auto status = play.wait_exit(10s);
      REQUIRE(status);
      err.drain(2s);
      INFO(err.text());
      CHECK(WIFEXITED(*status));
      CHECK(svc_test::exit_code(*status) == 128 + sig);
      const int64_t n =
          faults_test::find_number(err.text(), "interrupted \\(" + name + "\\): ([0-9]+) frames written to " +
                                                   log.string() + " and " + track.string());
      CHECK(n > 0);
      CHECK_THAT(err.text(), Catch::Contains("kept"));
      const LogCheck c = check_log(log, "ROPETRACK_ROPE_STATE");
      CHECK(c.corrupt == 0);
      CHECK(c.rope_states == n);
      const std::string text = svc_test::read_text(track);
      REQUIRE_FALSE(text.empty());
      CHECK(text.back() == '\n');  // ends with a complete line
      CHECK(static_cast<int64_t>(svc_test::lines_of(text).size()) == n + 1);  // the header, then one line per state
    }
    {
      const fs::path s = dir / "S.lcmlog";
      StderrPipe err(dir / "rec.fifo");
      Child record({rt, "record", "--source", "synthetic:static", "--realtime", "--out", s.string()}, {},
                   dir / "rec.out", err.path());
      REQUIRE(err.wait_for("recording synthetic:static", 30s));
      REQUIRE(wait_until([&] { return fs::file_size(s) > 0; }));
      record.signal(sig);
      const auto status = record.wait_exit(10s);
      REQUIRE(status);
      err.drain(2s);
      INFO(err.text());
      CHECK(WIFEXITED(*status));
      CHECK(svc_test::exit_code(*status) == 128 + sig);
      const int64_t n = faults_test::find_number(
          err.text(), "interrupted \\(" + name + "\\): ([0-9]+) frames written to " + s.string());
      CHECK(n > 0);
      const LogCheck c = check_log(s, "ROPETRACK_FRAME");
      CHECK(c.corrupt == 0);
      CHECK(c.rope_states == n);
    }
    fs::remove_all(dir);
  }
}
