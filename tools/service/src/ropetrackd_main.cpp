// ropetrackd: the service. Config file -> source -> tracker -> LCM, under systemd (Type=notify).
// Thin: flags and config here, the pipeline in ropetrack/service/daemon.hpp.
#include <pthread.h>
#include <signal.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <atomic>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "ropetrack/estimator/printable.hpp"
#include "ropetrack/estimator/tracker/tracker.hpp"
#include "ropetrack/config/config.hpp"
#include "ropetrack/service/daemon.hpp"
#include "ropetrack/service/logging.hpp"
#include "ropetrack/config/options_io.hpp"

using ropetrack::config::ConfigError;
using ropetrack::config::DaemonOptions;
using ropetrack::config::load_config;
using ropetrack::config::parse_log_level;
using ropetrack::config::RopetrackConfig;

namespace {

using namespace ropetrack::service;

constexpr const char* kDefaultConfigPath = "/etc/ropetrack/ropetrack.yaml";

// Errors before the pipeline runs: one line, naming the file and the key, no timestamp.
int startup_error(bool journal, const std::string& message, int status) {
  const std::string line =
      (journal ? "<3>" : "") + std::string("ropetrackd: error: ") + ropetrack::escape_control_bytes(message) + "\n";
  std::fputs(line.c_str(), stderr);
  return status;
}

// The config as the command line gives it: the file, then --set, then the flags.
struct ConfigInputs {
  std::string path;
  std::vector<std::string> overrides;
  std::string source, lcm_url, channel_prefix, log_level, record_dir;
  bool publish_frames = false, realtime = false;
};

RopetrackConfig load_daemon_config(const ConfigInputs& in) {
  RopetrackConfig config = load_config(in.path, in.overrides);
  DaemonOptions& d = config.daemon;
  if (!in.source.empty()) d.source = in.source;
  if (!in.lcm_url.empty()) d.lcm_url = in.lcm_url;
  if (!in.channel_prefix.empty()) d.channel_prefix = in.channel_prefix;
  if (!in.log_level.empty()) d.log_level = in.log_level;
  if (!in.record_dir.empty()) d.record_dir = in.record_dir;
  if (in.publish_frames) d.publish_frames = true;
  if (in.realtime) d.realtime = true;
  if (std::string error; !config.is_valid(&error)) {
    throw ConfigError(in.path + " with command-line overrides: " + error);
  }
  return config;
}

const char* signal_name(int signal) {
  switch (signal) {
    case SIGTERM: return "SIGTERM";
    case SIGINT: return "SIGINT";
    case SIGQUIT: return "SIGQUIT";
    case SIGHUP: return "SIGHUP";
    case SIGUSR1: return "SIGUSR1";
    case SIGUSR2: return "SIGUSR2";
    case SIGALRM: return "SIGALRM";
  }
  return "a signal";
}

// What the signal thread shares with main: the running daemon (to stop it), a reloaded config,
// and whether a stop was asked for. A stop always wins over a reload, whichever comes first and
// in whatever phase (a daemon running, or between two): once `stop_requested` is set no reload is
// taken and no daemon is started again.
struct Control {
  std::mutex mutex;
  Daemon* daemon = nullptr;
  std::optional<RopetrackConfig> reloaded;  // set by SIGHUP with a usable config; main restarts with it
  bool stop_requested = false;
  std::atomic<bool> exiting{false};
};

int run_daemon(const ConfigInputs& inputs, RopetrackConfig config, bool journal) {
  LogConfig log_config;
  log_config.journal = journal;
  parse_log_level(config.daemon.log_level, log_config.level);
  configure_logging(log_config);

  // Signals are taken by one thread with sigwait (so the "handler" may do anything); every other
  // thread, started after this, inherits the blocked mask. The documented set (README, Service):
  // TERM, INT and QUIT stop; HUP reloads the config; USR1, USR2 and ALRM are logged and ignored.
  // No signal ends that thread: main wakes it at exit with SIGUSR1 and `exiting` set.
  sigset_t signals;
  sigemptyset(&signals);
  for (const int sig : {SIGTERM, SIGINT, SIGQUIT, SIGHUP, SIGUSR1, SIGUSR2, SIGALRM}) sigaddset(&signals, sig);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  ::signal(SIGPIPE, SIG_IGN);

  Control control;
  std::thread signal_thread([&] {
    pthread_setname_np(pthread_self(), "rt-signal");
    run_or_exit_on_oom("the signal thread", [&] {
      for (;;) {
        int received = 0;
        if (sigwait(&signals, &received) != 0) continue;
        if (control.exiting.load()) return;
        const std::string name = signal_name(received);
        if (received == SIGTERM || received == SIGINT || received == SIGQUIT) {
          log_info("received " + name + ": stopping");
          std::lock_guard lock(control.mutex);
          control.stop_requested = true;
          control.reloaded.reset();
          if (control.daemon) control.daemon->request_stop();
        } else if (received == SIGHUP) {
          {
            std::lock_guard lock(control.mutex);
            if (control.stop_requested) {
              log_info("received SIGHUP: ignored, the daemon is stopping");
              continue;
            }
          }
          try {
            RopetrackConfig next = load_daemon_config(inputs);
            ropetrack::tracker::Tracker check(next.tracker);  // a config the tracker refuses is refused here
            // The new source and LCM URL are tried before the running ones are torn down, as
            // --check-config does: one that cannot be used is refused and the daemon goes on. A
            // camera that is busy now (the running daemon holds it) is not a refusal.
            const StartupCheck usable = check_startup(next.daemon);
            if (!usable.error.empty()) throw ConfigError(usable.error);
            log_info("received SIGHUP: " + inputs.path + " is valid; restarting the source and the tracker with it");
            std::lock_guard lock(control.mutex);
            if (control.stop_requested) continue;
            control.reloaded = std::move(next);
            if (control.daemon) control.daemon->request_stop();
          } catch (const std::exception& e) {
            if (ropetrack::driver::is_out_of_memory(e)) throw;
            log_error(
                std::string("received SIGHUP: the new config is not used, the daemon goes on with the old one: ") +
                e.what());
          }
        } else {
          log_info("received " + name + ": ignored (TERM, INT or QUIT stop; HUP reloads the config)");
        }
      }
    });
  });

  // Whatever ends this function, the signal thread is told to return and joined first: a joinable
  // std::thread destroyed by unwinding would call std::terminate (an abort, not a status).
  struct SignalThreadStop {
    Control& control;
    std::thread& thread;
    ~SignalThreadStop() {
      if (!thread.joinable()) return;
      control.exiting = true;
      pthread_kill(thread.native_handle(), SIGUSR1);
      thread.join();
    }
  } signal_thread_stop{control, signal_thread};

  int status = kExitOk;
  bool stuck = false;
  bool reloaded = false;  // this pass runs a reloaded config
  std::optional<RopetrackConfig> previous;  // the config that ran before the reload, to go back to
  for (;;) {
    std::unique_ptr<ropetrack::tracker::Tracker> tracker;
    try {
      tracker = std::make_unique<ropetrack::tracker::Tracker>(config.tracker);
    } catch (const std::exception& e) {
      if (ropetrack::driver::is_out_of_memory(e)) exit_out_of_memory("creating the tracker");
      log_error(inputs.path + ": " + e.what());
      status = kExitConfig;
      break;
    }
    Daemon daemon(config.daemon, [&tracker](const ropetrack::RgbdFrame& frame) { return tracker->step(frame); });
    daemon.set_segmentation(config.tracker.perception.segmentation);
    {
      std::lock_guard lock(control.mutex);
      if (control.stop_requested) break;  // a stop between two daemons: none is started
      control.daemon = &daemon;
    }
    status = daemon.run();
    stuck = daemon.capture_stuck();
    std::lock_guard lock(control.mutex);
    control.daemon = nullptr;
    if (stuck || control.stop_requested) break;
    if (!control.reloaded) {
      // A reloaded config whose source or LCM URL failed after all (checked when it was taken,
      // but a file or a device can change in between): back to the config that ran before.
      if (!reloaded || daemon.started() || !previous) break;
      log_error("reloaded: the new config could not start (above); going on with the previous one");
      config = std::move(*previous);
      previous.reset();
      reloaded = false;
      status = kExitOk;
      config.daemon.lcm_url = lcm_url_for_reload(resolve_lcm_url(config.daemon.lcm_url));
      continue;
    }
    previous = std::move(config);
    config = std::move(*control.reloaded);
    control.reloaded.reset();
    reloaded = true;
    // A reload never truncates an output: a file:// log the daemon was writing is appended to.
    bool appending = false;
    const std::string url = lcm_url_for_reload(resolve_lcm_url(config.daemon.lcm_url), &appending);
    if (appending) config.daemon.lcm_url = url;
    configure_logging([&] {
      LogConfig c = log_config;
      parse_log_level(config.daemon.log_level, c.level);
      return c;
    }());
    log_info(std::string("reloaded: starting again with the new config") +
             (appending ? " (LCM " + url + ": appending to the log, a reload never truncates it)" : ""));
  }
  control.exiting = true;
  pthread_kill(signal_thread.native_handle(), SIGUSR1);
  signal_thread.join();
  if (stuck) std::_Exit(status);  // a driver thread still inside read()
  return status;
}

}  // namespace

static int daemon_main(int argc, char** argv) {
  CLI::App app{
      "ropetrackd: the rope tracking service. Reads a camera (or a recording), tracks the rope and\n"
      "publishes PREFIX_ROPE_STATE, PREFIX_CLOUD, PREFIX_STATUS (and PREFIX_FRAME with\n"
      "--publish-frames) over LCM. Runs under systemd as Type=notify (READY=1 after the first\n"
      "tracked frame, WATCHDOG=1, STATUS=). SIGTERM, SIGINT or SIGQUIT stop it cleanly; SIGHUP\n"
      "reloads the config (a bad one is logged and the old one kept); SIGUSR1, SIGUSR2 and SIGALRM\n"
      "are logged and ignored.\n"
      "Exit status: 0 stopped or end of recording; 1 runtime failure; 71 out of memory;\n"
      "78 bad config, source URI or LCM URL."};
  app.set_version_flag("--version", std::string("ropetrackd ") + ROPETRACK_VERSION);
  ConfigInputs inputs;
  inputs.path = kDefaultConfigPath;
  bool check_only = false;
  app.add_option("-c,--config", inputs.path, "YAML config file (every key: `ropetrack config --defaults`)")
      ->capture_default_str();
  app.add_option(
      "--source", inputs.source,
      "frame source URI, overrides daemon.source (openni, freenect, oni:PATH, lcmlog:PATH, tum:DIR, synthetic:SCENE)");
  app.add_option(
      "--lcm-url", inputs.lcm_url,
      "LCM provider URL, overrides daemon.lcm_url (default: $LCM_DEFAULT_URL, else udpm://239.255.76.67:7667?ttl=0)");
  app.add_option("--channel-prefix", inputs.channel_prefix, "channel prefix, overrides daemon.channel_prefix");
  app.add_flag("--publish-frames", inputs.publish_frames,
               "also publish every raw frame on PREFIX_FRAME (for lcm-logger)");
  app.add_flag("--realtime", inputs.realtime, "offline sources: pace frames by their timestamps");
  app.add_option("--record-dir", inputs.record_dir,
                 "record everything published to DIR/ropetrack-<UTC time>.lcmlog (an existing directory, absolute "
                 "path); overrides daemon.record_dir");
  app.add_option("--log-level", inputs.log_level, "error, warning, info or debug; overrides daemon.log_level");
  app.add_option("--set", inputs.overrides, "override one config key, e.g. --set tracking.num_nodes=40 (repeatable)");
  app.add_flag("--check-config", check_only,
               "load and validate the config, open the source once and try the LCM URL, print the result and exit (78 "
               "if unusable)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  const bool journal = stderr_is_journal();
  int status = kExitOk;
  run_or_exit_on_oom("start-up", [&] {
    RopetrackConfig config;
    try {
      config = load_daemon_config(inputs);
    } catch (const std::exception& e) {
      if (ropetrack::driver::is_out_of_memory(e)) throw;  // exit 71, not a config error
      status = startup_error(journal, e.what(), kExitConfig);
      return;
    }
    try {
      ropetrack::tracker::Tracker check(config.tracker);
    } catch (const std::exception& e) {
      if (ropetrack::driver::is_out_of_memory(e)) throw;
      status = startup_error(journal, inputs.path + ": " + e.what(), kExitConfig);
      return;
    }
    if (check_only) {
      // The source and the LCM URL are tried as the daemon would use them (EX_CONFIG if unusable).
      const StartupCheck check = check_startup(config.daemon);
      if (!check.error.empty()) {
        status = startup_error(journal, check.error, kExitConfig);
        return;
      }
      std::printf("%s: OK (source %s, LCM %s, channels %s_*)\n", inputs.path.c_str(), config.daemon.source.c_str(),
                  resolve_lcm_url(config.daemon.lcm_url).c_str(), config.daemon.channel_prefix.c_str());
      if (!check.note.empty())
        std::printf("note: %s (the daemon retries every %g s)\n", check.note.c_str(), config.daemon.reopen_interval_s);
      return;
    }
    status = run_daemon(inputs, std::move(config), journal);
  });
  return status;
}

int main(int argc, char** argv) {
  // Out of memory anywhere in main, the flag parsing included, is status 71 with a line.
  int status = kExitFailure;
  run_or_exit_on_oom("start-up", [&] { status = daemon_main(argc, argv); });
  return status;
}
