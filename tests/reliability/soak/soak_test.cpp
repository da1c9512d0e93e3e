// A short soak: one tracker through thousands of synthetic frames with the resident set sampled;
// after the warm-up it must stay within 1 MB (the criterion of the 100,000-frame `ropetrack soak`).
#include <catch2/catch.hpp>
#include <opencv2/core.hpp>

#include "ropetrack/config/config.hpp"
#include "ropetrack/offline/soak.hpp"

using ropetrack::config::load_config;

using namespace ropetrack;
using namespace ropetrack::offline;

TEST_CASE("resident set is read from /proc/self/status", "[soak]") {
  const int64_t before = resident_set_kb();
  REQUIRE(before > 0);
  // 64 MB touched page by page shows in VmRSS.
  std::vector<char> block(64 << 20);
  for (size_t i = 0; i < block.size(); i += 4096) block[i] = static_cast<char>(i);
  const int64_t after = resident_set_kb();
  CHECK(after - before > 60 * 1024);
  CHECK(block[4096] == static_cast<char>(4096));
}

TEST_CASE("soak options are checked", "[soak]") {
  const auto config = load_config("");
  SoakOptions o;
  o.frames = 10;
  o.warmup = 10;
  CHECK_THROWS_AS(run_soak(o, config.tracker), std::invalid_argument);
  o.warmup = 2;
  o.scene = "no_such_scene";
  CHECK_THROWS_AS(run_soak(o, config.tracker), std::invalid_argument);
}

TEST_CASE("tracker loop memory is flat after warm-up (ping-pong scene)", "[soak]") {
  cv::setNumThreads(1);
  const auto config = load_config("");
  SoakOptions o;
  o.scene = "slow_motion";  // continuous motion: the tracker keeps tracking, never re-initialises
  o.frames = 1500;  // 5 passes over the scene's 290 rope frames, about 13 s of one core in Release
  o.warmup = 500;
  o.sample_every = 100;
  const SoakResult r = run_soak(o, config.tracker);
  INFO("rss after warm-up " << r.baseline.rss_kb << " kB, end " << r.end.rss_kb << " kB, max growth "
                            << r.max_rss_growth_kb << " kB; heap growth " << r.max_heap_growth_bytes << " B");
  CHECK(r.frames == 1500);
  CHECK(r.baseline.frame == 500);
  CHECK(r.end.frame == 1500);
  CHECK(r.samples.size() == 16);  // frame 0, then every 100
  // The rope is tracked through the turns of the ping-pong (no loss from a jump).
  const int64_t tracked = r.status_counts[2] + r.status_counts[3];
  CHECK(tracked > 1450);
  CHECK(r.status_counts[4] == 0);
#if defined(__SANITIZE_ADDRESS__)
  // ASan's quarantine keeps freed blocks resident (up to 256 MB): the resident set says nothing
  // about leaks there; LeakSanitizer checks them at exit instead (soak.lsan_tracker_loop).
  WARN("ASan build: growth not checked (" << r.max_rss_growth_kb << " kB)");
#else
  CHECK(r.max_rss_growth_kb < 1024);
#endif
}
