#pragma once
// A minimal HTTP server for `ropetrack view --live` on a headless computer (POSIX sockets, one
// thread per client, at most kMaxClients; when all are taken, the oldest still sending its request
// is dropped for a new one, so clients that trickle a request in cannot hold every slot): `GET /`
// or `/stream` answers
// multipart/x-mixed-replace with one JPEG part per published image (what browsers and most
// MJPEG viewers show as a video), `GET /frame.jpg` the last image; other paths 404.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace ropetrack::offline {

/// "HOST:PORT" -> host and port (0..65535); throws naming the value.
void parse_host_port(const std::string& text, std::string& host, int& port);
/// True for an address only this computer reaches: 127.0.0.0/8 or "localhost".
bool is_loopback_host(const std::string& host);

class MjpegServer {
 public:
  static constexpr int kMaxClients = 16;
  /// A request must be complete this long after the connection (whatever trickles in meanwhile);
  /// a client that is too slow is dropped.
  static constexpr int kRequestDeadlineMs = 2000;
  static constexpr const char* kBoundary = "ropetrackframe";
  /// Binds HOST:PORT (port 0: any free port) and starts serving. Throws, naming the address and
  /// the errno, when it cannot bind.
  explicit MjpegServer(const std::string& host_port);
  ~MjpegServer();
  MjpegServer(const MjpegServer&) = delete;
  MjpegServer& operator=(const MjpegServer&) = delete;

  int port() const { return port_; }
  const std::string& host() const { return host_; }
  /// The image that /frame.jpg answers and /stream sends next.
  void publish(std::vector<uint8_t> jpeg);
  /// Closes the socket and every connection, joins the threads (the destructor calls it).
  void stop();

 private:
  struct Client {
    int fd = -1;
    std::thread thread;
    std::atomic<bool> done{false};
    std::atomic<bool> requesting{true};  ///< its request has not been read yet
    bool evicted = false;  ///< shut down to make room for a new client (mutex_)
  };
  void accept_loop();
  void serve(Client* client);
  bool stream(int fd);

  std::string host_;
  int port_ = 0;
  int listen_fd_ = -1;
  int wake_pipe_[2] = {-1, -1};
  std::thread acceptor_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::shared_ptr<const std::vector<uint8_t>> jpeg_;
  uint64_t sequence_ = 0;
  bool stopping_ = false;
  std::list<Client> clients_;  // guarded by mutex_
};

}  // namespace ropetrack::offline
