// Recording under faults: a log cut anywhere in its last event reads to its last complete event;
// SIGTERM at random moments (fixed seed) during ropetrackd's recording and during `ropetrack
// record` leaves a readable log holding every event the process reported; SIGKILL loses nothing
// the daemon had reported as recorded; rotation; record_dir validation (exit 78, no symlinks);
// a full disk (a 1 MiB tmpfs in a private mount namespace): one clear error, tracking and
// publishing go on, recording resumes when space is freed, SIGTERM exits 0.
#include <catch2/catch.hpp>

#include <random>

#include "faults_util.hpp"
#include "ropetrack/wire/codec.hpp"
#include "ropetrack/driver/lcmlog_source.hpp"
#include "ropetrack/point_cloud_t.hpp"
#include "ropetrack/rgbd_frame_t.hpp"
#include "ropetrack/rope_state_t.hpp"
#include "ropetrack/service/recorder.hpp"

using namespace std::chrono_literals;
using faults_test::StderrPipe;
using svc_test::Child;
using svc_test::NotifySocket;
namespace fs = std::filesystem;

namespace {

ropetrack::RgbdFrame small_frame(int64_t sequence) {
  ropetrack::RgbdFrame f;
  f.utime = 1000000 + sequence * 33333;
  f.sequence = sequence;
  f.intrinsics.width = 8;
  f.intrinsics.height = 6;
  f.intrinsics.fx = f.intrinsics.fy = 5;
  f.intrinsics.cx = 4;
  f.intrinsics.cy = 3;
  f.bgr = cv::Mat(6, 8, CV_8UC3, cv::Scalar(10, 20, static_cast<double>(sequence % 200)));
  f.depth_mm = cv::Mat(6, 8, CV_16UC1, cv::Scalar(static_cast<double>(800 + sequence)));
  return f;
}

int count_frames(const fs::path& log) {
  ropetrack::driver::SourceOptions options;
  ropetrack::driver::LcmLogSource source(log.string(), options);
  ropetrack::RgbdFrame frame;
  int n = 0;
  while (source.read(frame) == ropetrack::driver::SourceStatus::kFrame) {
    CHECK(frame.sequence == n);
    ++n;
  }
  return n;
}

std::string daemon_config(const fs::path& dir, const std::string& extra = "") {
  const fs::path path = dir / "c.yaml";
  std::ofstream(path) << "daemon:\n  status_period: 0.1\n" << extra;
  return path.string();
}

}  // namespace

TEST_CASE("faults: an LCM log cut at any byte of its last event reads to its last complete event", "[faults]") {
  const auto dir = svc_test::make_temp_dir("cut");
  const fs::path log = dir / "frames.lcmlog";
  std::string error;
  int64_t before_last = 0;
  {
    auto writer = ropetrack::wire::LcmLogWriter::create_path(log.string(), &error);
    REQUIRE(writer);
    for (int i = 0; i < 5; ++i) {
      const auto msg = ropetrack::wire::to_lcm(small_frame(i));
      std::vector<uint8_t> bytes(static_cast<size_t>(msg.getEncodedSize()));
      msg.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
      if (i == 4) before_last = writer->bytes();
      REQUIRE(writer->write("ROPETRACK_FRAME", msg.utime, bytes.data(), bytes.size(), &error));
      CHECK(static_cast<int64_t>(fs::file_size(log)) == writer->bytes());  // flushed per event
    }
    REQUIRE(writer->close(&error));
  }
  REQUIRE(count_frames(log) == 5);
  const std::string bytes = svc_test::read_text(log);
  const fs::path cut = dir / "cut.lcmlog";
  int cuts = 0;
  for (size_t size = static_cast<size_t>(before_last); size < bytes.size();
       size += size < static_cast<size_t>(before_last) + 64 ? 1 : 3) {  // each header byte, then every 3rd
    std::ofstream(cut, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(size));
    INFO("cut at byte " << size << " of " << bytes.size() << " (last event from " << before_last << ")");
    REQUIRE(svc_test::read_lcm_log(cut).size() == 4);  // LCM's reader
    REQUIRE(count_frames(cut) == 4);  // the lcmlog: source
    ++cuts;
  }
  CHECK(cuts > 64);
  fs::remove_all(dir);
}

TEST_CASE("faults: recordings never write through a symlink and record_dir must be an absolute existing directory",
          "[faults]") {
  const auto dir = svc_test::make_temp_dir("paths");
  std::ofstream(dir / "victim") << "keep";
  fs::create_symlink(dir / "victim", dir / "link.lcmlog");
  std::string error;
  CHECK_FALSE(ropetrack::wire::LcmLogWriter::create_path((dir / "link.lcmlog").string(), &error));
  CHECK(error.find("symbolic link") != std::string::npos);
  CHECK(svc_test::read_text(dir / "victim") == "keep");

  // `ropetrack record --out` a symlink: refused, the target untouched.
  {
    Child record({svc_test::ropetrack_path(), "record", "--source", "synthetic:static", "--frames", "2", "--out",
                  (dir / "link.lcmlog").string()},
                 {}, dir / "out", dir / "err");
    const auto status = record.wait_exit(20s);
    REQUIRE(status);
    CHECK(svc_test::exit_code(*status) == 1);
    CHECK(svc_test::read_text(dir / "err").find("symbolic link") != std::string::npos);
    CHECK(svc_test::read_text(dir / "victim") == "keep");
  }

  struct Case {
    std::string record_dir, expect;
  };
  std::ofstream(dir / "a_file") << "x";
  const std::vector<Case> cases{
      {"relative/dir", "daemon.record_dir = 'relative/dir': must be an absolute path"},
      {(dir / "missing").string(), "daemon.record_dir = '" + (dir / "missing").string() + "': no such directory"},
      {(dir / "a_file").string(), "daemon.record_dir = '" + (dir / "a_file").string() + "': not a directory"},
  };
  for (const auto& c : cases) {
    Child child({svc_test::ropetrackd_path(), "--config", daemon_config(dir), "--source", "synthetic:static",
                 "--lcm-url", "memq://", "--record-dir", c.record_dir},
                {}, dir / "out", dir / "err");
    const auto status = child.wait_exit(20s);
    REQUIRE(status);
    const std::string err = svc_test::read_text(dir / "err");
    INFO(err);
    CHECK(svc_test::exit_code(*status) == 78);
    CHECK(svc_test::lines_of(err).size() == 1);
    CHECK(err.find(c.expect) != std::string::npos);
  }
  // A symlink planted where the daemon's next file would go is never followed (O_EXCL|O_NOFOLLOW).
  const fs::path rec = dir / "rec";
  fs::create_directory(rec);
  std::string name_error;
  const int dir_fd = ::open(rec.c_str(), O_RDONLY | O_DIRECTORY);
  fs::create_symlink(dir / "victim", rec / "planted.lcmlog");
  CHECK_FALSE(ropetrack::wire::LcmLogWriter::create_in(dir_fd, "planted.lcmlog", "planted", &name_error));
  CHECK_FALSE(ropetrack::wire::LcmLogWriter::create_in(dir_fd, "../escape.lcmlog", "escape", &name_error));
  CHECK_FALSE(fs::exists(dir / "escape.lcmlog"));
  ::close(dir_fd);
  CHECK(svc_test::read_text(dir / "victim") == "keep");
  fs::remove_all(dir);
}

TEST_CASE("faults: ropetrackd rotates its recording at record_max_mb with every file readable and nothing lost",
          "[faults]") {
  const auto dir = svc_test::make_temp_dir("rotate");
  const fs::path rec = dir / "rec";
  fs::create_directory(rec);
  Child child({svc_test::ropetrackd_path(), "--config", daemon_config(dir, "  record_max_mb: 1\n"), "--source",
               "synthetic:static", "--lcm-url", "memq://", "--record-dir", rec.string()},
              {}, dir / "out", dir / "err");
  const auto status = child.wait_exit(60s);
  REQUIRE(status);
  const std::string err = svc_test::read_text(dir / "err");
  INFO(err);
  REQUIRE(svc_test::exit_code(*status) == 0);
  const auto files = faults_test::recordings(rec);
  CHECK(files.size() >= 2);
  const std::regex name_re(R"(ropetrack-[0-9]{8}T[0-9]{6}\.[0-9]{6}Z\.lcmlog)");
  for (const auto& f : files) {
    CHECK(std::regex_match(f.filename().string(), name_re));
    CHECK(fs::file_size(f) <= (1u << 20));
  }
  const auto events = faults_test::read_recordings(rec);
  const auto states = svc_test::decode_channel<ropetrack::rope_state_t>(events, "ROPETRACK_ROPE_STATE");
  REQUIRE(states.size() == 150);  // synthetic:static, offline: every frame
  for (size_t i = 0; i < states.size(); ++i) CHECK(states[i].sequence == static_cast<int64_t>(i));
  CHECK(faults_test::find_number(err, "recording: ([0-9]+) events written") == static_cast<int64_t>(events.size()));
  CHECK(faults_test::find_number(err, "events written \\([0-9]+ bytes\\) in ([0-9]+) files") ==
        static_cast<int64_t>(files.size()));
  fs::remove_all(dir);
}

TEST_CASE("faults: SIGTERM at random moments during ropetrackd's recording: every reported event is in the log",
          "[faults]") {
  std::mt19937 random(8);
  std::uniform_int_distribution<int> delay_ms(0, 600);
  const int trials = 10;
  int64_t lost = 0, total_events = 0, min_states = 1 << 30, max_states = 0, not_published = 0;
  for (int trial = 0; trial < trials; ++trial) {
    const auto dir = svc_test::make_temp_dir("term");
    const fs::path rec = dir / "rec";
    fs::create_directory(rec);
    NotifySocket notify(dir / "notify.sock");
    Child child({svc_test::ropetrackd_path(), "--config", daemon_config(dir), "--source", "synthetic:static",
                 "--lcm-url", "memq://", "--record-dir", rec.string()},
                {"NOTIFY_SOCKET=" + notify.path()}, dir / "out", dir / "err");
    REQUIRE(notify.wait_for("READY=1", 30s));
    // The random moment (not a synchronisation: any moment must be safe).
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms(random)));
    const auto signalled = svc_test::Clock::now();
    child.signal(SIGTERM);
    const auto status = child.wait_exit(5s);
    REQUIRE(status);
    const auto stop_time = svc_test::Clock::now() - signalled;
    const std::string err = svc_test::read_text(dir / "err");
    INFO("trial " << trial << "\n" << err);
    CHECK(svc_test::exit_code(*status) == 0);
    CHECK(stop_time < 1s);  // systemd's contract (issue 7), recording included
    const int64_t reported = faults_test::find_number(err, "recording: ([0-9]+) events written");
    const int64_t tracked = faults_test::find_number(err, " ([0-9]+) tracked,");
    const int64_t publish_queue_drops = faults_test::find_number(err, " ([0-9]+) by the publish queue");
    CHECK(faults_test::find_number(err, "events written .* ([0-9]+) dropped") == 0);
    const auto files = faults_test::recordings(rec);
    REQUIRE(files.size() == 1);
    CHECK(static_cast<int64_t>(fs::file_size(files[0])) ==
          faults_test::find_number(err, "events written \\(([0-9]+) bytes\\)"));
    const auto events = svc_test::read_lcm_log(files[0]);
    const auto states = svc_test::decode_channel<ropetrack::rope_state_t>(events, "ROPETRACK_ROPE_STATE");
    const auto clouds = svc_test::decode_channel<ropetrack::point_cloud_t>(events, "ROPETRACK_CLOUD");
    CHECK(static_cast<int64_t>(events.size()) == reported);
    // Every frame tracked before the stop is in the log, unless the publish queue said it dropped it.
    CHECK(static_cast<int64_t>(states.size()) == tracked - publish_queue_drops);
    CHECK(clouds.size() == states.size());
    for (size_t i = 0; i < states.size(); ++i) CHECK(states[i].sequence == static_cast<int64_t>(i));
    lost += reported - static_cast<int64_t>(events.size());
    not_published += publish_queue_drops;
    total_events += static_cast<int64_t>(events.size());
    min_states = std::min<int64_t>(min_states, static_cast<int64_t>(states.size()));
    max_states = std::max<int64_t>(max_states, static_cast<int64_t>(states.size()));
    fs::remove_all(dir);
  }
  WARN("ropetrackd SIGTERM: " << trials << " trials, " << total_events << " events recorded, rope states per trial "
                              << min_states << ".." << max_states << ", events lost " << lost
                              << ", tracked frames left unpublished at the stop " << not_published);
  CHECK(lost == 0);
  CHECK(max_states > min_states);  // the signal did land at different moments
}

TEST_CASE("faults: SIGKILL during ropetrackd's recording loses no event it had reported as recorded", "[faults]") {
  std::mt19937 random(9);
  std::uniform_int_distribution<int> wanted(5, 200);
  for (int trial = 0; trial < 4; ++trial) {
    const auto dir = svc_test::make_temp_dir("kill");
    const fs::path rec = dir / "rec";
    fs::create_directory(rec);
    NotifySocket notify(dir / "notify.sock");
    Child child({svc_test::ropetrackd_path(), "--config", daemon_config(dir), "--source", "synthetic:static",
                 "--lcm-url", "memq://", "--record-dir", rec.string()},
                {"NOTIFY_SOCKET=" + notify.path()}, dir / "out", dir / "err");
    const int64_t target = wanted(random);
    int64_t reported = -1;
    const auto deadline = svc_test::Clock::now() + 30s;
    while (reported < target && svc_test::Clock::now() < deadline) {
      const auto m = notify.receive(5s);
      if (!m) break;
      if (m->rfind("STATUS=", 0) == 0) reported = faults_test::find_number(*m, "recorded ([0-9]+) events");
    }
    child.signal(SIGKILL);
    REQUIRE(child.wait_exit(5s));
    INFO("trial " << trial << ": killed after STATUS= reported " << reported << " events recorded");
    REQUIRE(reported >= target);
    const auto files = faults_test::recordings(rec);
    REQUIRE(files.size() == 1);
    const auto events = svc_test::read_lcm_log(files[0]);
    CHECK(static_cast<int64_t>(events.size()) >= reported);
    fs::remove_all(dir);
  }
}

TEST_CASE("faults: SIGTERM at random moments during `ropetrack record`: the log holds every frame it reported",
          "[faults]") {
  std::mt19937 random(7);
  std::uniform_int_distribution<int> delay_ms(0, 300);
  const int trials = 20;
  int64_t lost = 0, total = 0, min_frames = 1 << 30, max_frames = 0;
  // Two recordings at a time (their start-up dominates the run time), each signalled at its own
  // random moment after it said it was recording.
  struct Run {
    fs::path dir;
    std::unique_ptr<StderrPipe> err;
    std::unique_ptr<Child> child;
    int delay_ms = 0;
  };
  for (int pair = 0; pair < trials / 2; ++pair) {
    Run runs[2];
    for (Run& r : runs) {
      r.dir = svc_test::make_temp_dir("recterm");
      r.err = std::make_unique<StderrPipe>(r.dir / "err.fifo");
      r.child = std::make_unique<Child>(
          std::vector<std::string>{svc_test::ropetrack_path(), "record", "--source", "synthetic:static", "--realtime",
                                   "--out", (r.dir / "session.lcmlog").string()},
          std::vector<std::string>{}, r.dir / "out", r.err->path());
      r.delay_ms = delay_ms(random);
    }
    for (Run& r : runs) REQUIRE(r.err->wait_for("recording synthetic:static", 30s));  // handlers in place
    const auto started = svc_test::Clock::now();
    Run* order[2] = {&runs[0], &runs[1]};
    if (order[1]->delay_ms < order[0]->delay_ms) std::swap(order[0], order[1]);
    for (Run* r : order) {
      // The random moment (not a synchronisation: any moment must be safe).
      std::this_thread::sleep_until(started + std::chrono::milliseconds(r->delay_ms));
      r->child->signal(SIGTERM);
    }
    for (Run& r : runs) {
      const auto status = r.child->wait_exit(5s);
      REQUIRE(status);
      r.err->drain(1s);
      const std::string out = svc_test::read_text(r.dir / "out");
      INFO("pair " << pair << ", delay " << r.delay_ms << " ms\n" << out << r.err->text());
      CHECK(svc_test::exit_code(*status) == 143);  // 128 + SIGTERM: interrupted, the file finalised
      const int64_t reported = faults_test::find_number(out, "recorded ([0-9]+) frames");
      const int64_t last_utime = faults_test::find_number(out, "last utime ([0-9]+)");
      const fs::path log = r.dir / "session.lcmlog";
      const auto events = svc_test::read_lcm_log(log);
      const auto frames = svc_test::decode_channel<ropetrack::rgbd_frame_t>(events, "ROPETRACK_FRAME");
      CHECK(static_cast<int64_t>(frames.size()) == reported);
      if (!frames.empty()) CHECK(frames.back().utime == last_utime);
      CHECK(count_frames(log) == reported);  // and the lcmlog: source replays all of them
      lost += reported - static_cast<int64_t>(frames.size());
      total += static_cast<int64_t>(frames.size());
      min_frames = std::min<int64_t>(min_frames, static_cast<int64_t>(frames.size()));
      max_frames = std::max<int64_t>(max_frames, static_cast<int64_t>(frames.size()));
      r.child.reset();
      r.err.reset();
      fs::remove_all(r.dir);
    }
  }
  WARN("ropetrack record SIGTERM: " << trials << " trials, " << total << " frames recorded, per trial " << min_frames
                                    << ".." << max_frames << ", frames lost " << lost);
  CHECK(lost == 0);
  CHECK(max_frames > min_frames);
}

TEST_CASE("faults: disk full while recording - one clear error and tracking and publishing go on and recording resumes",
          "[faults]") {
  const auto dir = svc_test::make_temp_dir("full");
  const fs::path rec = dir / "rec";
  fs::create_directory(rec);
  std::string output;
  if (!faults_test::private_tmpfs_available(rec, &output)) {
    WARN("cannot mount a tmpfs in a private mount namespace here ("
         << output << "); the disk-full test is skipped for that reason only");
    fs::remove_all(dir);
    return;
  }
  NotifySocket notify(dir / "notify.sock");
  const fs::path published = dir / "published.lcmlog";
  // 1 MiB, a 944 KiB filler: full after a few frames (each ~15 KB of state and cloud); once the
  // filler is removed, room for about 60 more.
  const std::string script = "mount -t tmpfs -o size=1m tmpfs " + rec.string() + " && head -c 966656 /dev/zero > " +
                             (rec / "filler").string() + " && exec " + svc_test::ropetrackd_path() + " --config " +
                             daemon_config(dir, "  status_period: 0.1\n") +
                             " --source synthetic:static --realtime --record-dir " + rec.string() +
                             " --lcm-url file://" + published.string() + "?mode=w";
  StderrPipe err(dir / "err.fifo");
  Child child({"/usr/bin/unshare", "-m", "--propagation", "private", "sh", "-c", script},
              {"NOTIFY_SOCKET=" + notify.path()}, dir / "out", err.path());
  REQUIRE(notify.wait_for("READY=1", 30s));
  // The child's view of its tmpfs, while it runs.
  const fs::path child_rec = fs::path("/proc/" + std::to_string(child.pid()) + "/root") / rec.relative_path();
  REQUIRE(err.wait_for("No space left on device", 20s));
  INFO(err.text());
  const std::string error_line = err.text().substr(err.text().rfind('\n', err.text().find("No space left")) + 1);
  CHECK(error_line.find(" error: recording: cannot write to " + rec.string() + "/ropetrack-") != std::string::npos);
  // Tracking goes on: the tracked count grows by 20 frames after the error.
  int64_t frames_at_error = -1, frames = -1, errors = -1;
  while (notify.receive(2s)) {
    const std::string& m = notify.received.back();
    if (m.rfind("STATUS=", 0) != 0) continue;
    frames = faults_test::find_number(m, ", ([0-9]+) frames,");
    errors = faults_test::find_number(m, ", ([0-9]+) record write errors");
    if (errors > 0 && frames_at_error < 0) frames_at_error = frames;
    if (frames_at_error >= 0 && frames >= frames_at_error + 20) break;
  }
  CHECK(errors >= 1);
  CHECK(frames >= frames_at_error + 20);
  // What is on the full disk is a valid log (the torn tail was cut).
  auto files = faults_test::recordings(child_rec);
  REQUIRE(files.size() == 1);
  const size_t on_disk = svc_test::read_lcm_log(files[0]).size();
  CHECK(on_disk > 0);
  // Free the space: recording resumes after its back-off, in the same file.
  fs::remove(child_rec / "filler");
  CHECK(err.wait_for("recording: writing to " + rec.string(), 10s));
  std::optional<int64_t> recorded_after;
  while (notify.receive(2s)) {
    const auto n = faults_test::find_number(notify.received.back(), "recorded ([0-9]+) events");
    if (n > static_cast<int64_t>(on_disk) + 10) {
      recorded_after = n;
      break;
    }
  }
  CHECK(recorded_after);
  const auto events_after = svc_test::read_lcm_log(faults_test::recordings(child_rec).at(0));
  CHECK(events_after.size() > on_disk);

  child.signal(SIGTERM);
  const auto status = child.wait_exit(2s);
  REQUIRE(status);
  err.drain(1s);
  CHECK(svc_test::exit_code(*status) == 0);
  // Exactly one error-level line for the fault (later failed retries are debug-level).
  int error_lines = 0;
  for (const auto& line : svc_test::lines_of(err.text())) error_lines += line.find(" error: ") != std::string::npos;
  CHECK(error_lines == 1);
  CHECK(faults_test::find_number(err.text(), "([0-9]+) publish failures") == 0);
  // Publishing never stopped: every tracked frame's state went out over LCM (file:// here).
  const auto states =
      svc_test::decode_channel<ropetrack::rope_state_t>(svc_test::read_lcm_log(published), "ROPETRACK_ROPE_STATE");
  CHECK(static_cast<int64_t>(states.size()) == faults_test::find_number(err.text(), " ([0-9]+) tracked,"));
  CHECK(states.size() >= static_cast<size_t>(frames_at_error + 20));
  fs::remove_all(dir);
}

TEST_CASE("faults: `ropetrack record` on a full disk stops with the file and errno named and a readable log",
          "[faults]") {
  const auto dir = svc_test::make_temp_dir("recfull");
  const fs::path mnt = dir / "mnt";
  fs::create_directory(mnt);
  std::string output;
  if (!faults_test::private_tmpfs_available(mnt, &output)) {
    WARN("cannot mount a tmpfs in a private mount namespace here (" << output << "); skipped for that reason only");
    fs::remove_all(dir);
    return;
  }
  // 4 MiB holds two 640x480 frames (1.5 MB each), not three. The log is copied out of the
  // namespace (its tmpfs goes with it) for reading here.
  const fs::path copy = dir / "copy.lcmlog";
  const std::string script = "mount -t tmpfs -o size=4m tmpfs " + mnt.string() + " && " + svc_test::ropetrack_path() +
                             " record --source synthetic:static --frames 10 --out " + (mnt / "s.lcmlog").string() +
                             "; status=$?; cp " + (mnt / "s.lcmlog").string() + " " + copy.string() + "; exit $status";
  Child child({"/usr/bin/unshare", "-m", "--propagation", "private", "sh", "-c", script}, {}, dir / "out", dir / "err");
  const auto status = child.wait_exit(30s);
  REQUIRE(status);
  const std::string err = svc_test::read_text(dir / "err");
  const std::string out = svc_test::read_text(dir / "out");
  INFO(out << err);
  CHECK(svc_test::exit_code(*status) == 1);
  CHECK(err.find("ropetrack record: cannot write to " + (mnt / "s.lcmlog").string() + ": No space left on device") !=
        std::string::npos);
  const int64_t reported = faults_test::find_number(out, "recorded ([0-9]+) frames");
  CHECK(reported == 2);
  CHECK(count_frames(copy) == reported);  // the torn third frame was cut off
  CHECK(static_cast<int64_t>(svc_test::read_lcm_log(copy).size()) == reported);
  fs::remove_all(dir);
}

TEST_CASE("faults: ropetrackd's recording with publish_frames killed by SIGKILL replays through ropetrack play",
          "[faults]") {
  const auto dir = svc_test::make_temp_dir("replaykill");
  const fs::path rec = dir / "rec";
  fs::create_directory(rec);
  NotifySocket notify(dir / "notify.sock");
  Child child({svc_test::ropetrackd_path(), "--config", daemon_config(dir), "--source", "synthetic:static",
               "--publish-frames", "--lcm-url", "memq://", "--record-dir", rec.string()},
              {"NOTIFY_SOCKET=" + notify.path()}, dir / "out", dir / "err");
  int64_t reported = -1;
  const auto deadline = svc_test::Clock::now() + 30s;
  while (reported < 60 && svc_test::Clock::now() < deadline) {  // under 20 frames (frame, cloud, state; statuses)
    const auto m = notify.receive(5s);
    if (!m) break;
    if (m->rfind("STATUS=", 0) == 0) reported = faults_test::find_number(*m, "recorded ([0-9]+) events");
  }
  child.signal(SIGKILL);  // mid-write of a 1.5 MB frame, most likely
  REQUIRE(child.wait_exit(5s));
  REQUIRE(reported >= 60);
  const auto files = faults_test::recordings(rec);
  REQUIRE(files.size() == 1);
  const auto events = svc_test::read_lcm_log(files[0]);
  CHECK(static_cast<int64_t>(events.size()) >= reported);
  const auto frames = svc_test::decode_channel<ropetrack::rgbd_frame_t>(events, "ROPETRACK_FRAME");
  REQUIRE(frames.size() >= 10);
  for (size_t i = 0; i < frames.size(); ++i) CHECK(frames[i].sequence == static_cast<int64_t>(i));

  Child play({svc_test::ropetrack_path(), "play", "--quiet", "--source", "lcmlog:" + files[0].string()}, {},
             dir / "play_out", dir / "play_err");
  const auto status = play.wait_exit(60s);
  REQUIRE(status);
  const std::string out = svc_test::read_text(dir / "play_out");
  INFO(out << svc_test::read_text(dir / "play_err"));
  CHECK(svc_test::exit_code(*status) == 0);
  CHECK(faults_test::find_number(out, "frames: ([0-9]+)") == static_cast<int64_t>(frames.size()));
  fs::remove_all(dir);
}
