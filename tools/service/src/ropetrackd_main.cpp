// ropetrackd: the service. Config file -> source -> tracker -> LCM, under systemd (Type=notify).
// Thin: flags and config here, the pipeline in ropetrack/service/daemon.hpp.
#include <pthread.h>
#include <signal.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "ropetrack/estimator/tracker/tracker.hpp"
#include "ropetrack/config/config.hpp"
#include "ropetrack/service/daemon.hpp"
#include "ropetrack/service/logging.hpp"
#include "ropetrack/config/options_io.hpp"

namespace {

using namespace ropetrack::tools;

constexpr const char* kDefaultConfigPath = "/etc/ropetrack/ropetrack.yaml";

// Errors before the pipeline runs: one line, naming the file and the key, no timestamp.
int startup_error(bool journal, const std::string& message, int status) {
  const std::string line = (journal ? "<3>" : "") + std::string("ropetrackd: error: ") + message + "\n";
  std::fputs(line.c_str(), stderr);
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "ropetrackd: the rope tracking service. Reads a camera (or a recording), tracks the rope and\n"
      "publishes PREFIX_ROPE_STATE, PREFIX_CLOUD, PREFIX_STATUS (and PREFIX_FRAME with\n"
      "--publish-frames) over LCM. Runs under systemd as Type=notify (READY=1 after the first\n"
      "tracked frame, WATCHDOG=1, STATUS=). Stops cleanly on SIGTERM or SIGINT.\n"
      "Exit status: 0 stopped or end of recording; 1 runtime failure; 78 bad config or source URI."};
  app.set_version_flag("--version", std::string("ropetrackd ") + ROPETRACK_VERSION);
  std::string config_path = kDefaultConfigPath;
  std::string source, lcm_url, channel_prefix, log_level, record_dir;
  std::vector<std::string> overrides;
  bool publish_frames = false, realtime = false, check_only = false;
  app.add_option("-c,--config", config_path, "YAML config file (every key: `ropetrack config --defaults`)")
      ->capture_default_str();
  app.add_option("--source", source, "frame source URI, overrides daemon.source (openni, oni:PATH, lcmlog:PATH, tum:DIR, synthetic:SCENE)");
  app.add_option("--lcm-url", lcm_url, "LCM provider URL, overrides daemon.lcm_url (default: $LCM_DEFAULT_URL, else udpm://239.255.76.67:7667?ttl=0)");
  app.add_option("--channel-prefix", channel_prefix, "channel prefix, overrides daemon.channel_prefix");
  app.add_flag("--publish-frames", publish_frames, "also publish every raw frame on PREFIX_FRAME (for lcm-logger)");
  app.add_flag("--realtime", realtime, "offline sources: pace frames by their timestamps");
  app.add_option("--record-dir", record_dir,
                 "record everything published to DIR/ropetrack-<UTC time>.lcmlog (an existing directory, absolute path); overrides daemon.record_dir");
  app.add_option("--log-level", log_level, "error, warning, info or debug; overrides daemon.log_level");
  app.add_option("--set", overrides, "override one config key, e.g. --set tracking.num_nodes=40 (repeatable)");
  app.add_flag("--check-config", check_only, "load and validate the config, print the result and exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  const bool journal = stderr_is_journal();
  RopetrackConfig config;
  try {
    config = load_config(config_path, overrides);
  } catch (const std::exception& e) {
    return startup_error(journal, e.what(), kExitConfig);
  }
  DaemonOptions& d = config.daemon;
  if (!source.empty()) d.source = source;
  if (!lcm_url.empty()) d.lcm_url = lcm_url;
  if (!channel_prefix.empty()) d.channel_prefix = channel_prefix;
  if (!log_level.empty()) d.log_level = log_level;
  if (!record_dir.empty()) d.record_dir = record_dir;
  if (publish_frames) d.publish_frames = true;
  if (realtime) d.realtime = true;
  if (std::string error; !config.is_valid(&error)) {
    return startup_error(journal, config_path + " with command-line overrides: " + error, kExitConfig);
  }
  if (check_only) {
    std::printf("%s: OK (source %s, channels %s_*)\n", config_path.c_str(), d.source.c_str(), d.channel_prefix.c_str());
    return kExitOk;
  }

  LogConfig log_config;
  log_config.journal = journal;
  parse_log_level(d.log_level, log_config.level);
  configure_logging(log_config);

  std::unique_ptr<ropetrack::tracker::Tracker> tracker;
  try {
    tracker = std::make_unique<ropetrack::tracker::Tracker>(config.tracker);
  } catch (const std::exception& e) {
    return startup_error(journal, config_path + ": " + e.what(), kExitConfig);
  }

  // Signals are taken by one thread with sigwait (so the handler may do anything); every other
  // thread, started after this, inherits the blocked mask. SIGUSR1 ends that thread at exit.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGUSR1);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  ::signal(SIGPIPE, SIG_IGN);

  Daemon daemon(config.daemon, [&tracker](const ropetrack::RgbdFrame& frame) { return tracker->step(frame); });
  std::thread signal_thread([&] {
    pthread_setname_np(pthread_self(), "rt-signal");
    for (;;) {
      int received = 0;
      if (sigwait(&signals, &received) != 0) continue;
      if (received == SIGUSR1) return;
      log_info(std::string("received ") + (received == SIGTERM ? "SIGTERM" : "SIGINT"));
      daemon.request_stop();
    }
  });
  const int status = daemon.run();
  pthread_kill(signal_thread.native_handle(), SIGUSR1);
  signal_thread.join();
  if (daemon.capture_stuck()) std::_Exit(status);  // a driver thread still inside read()
  return status;
}
