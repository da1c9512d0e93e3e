#include "ropetrack/offline/mjpeg_server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <system_error>

namespace ropetrack::offline {
namespace {

std::string errno_text(int e) { return std::string(std::strerror(e)) + " (errno " + std::to_string(e) + ")"; }

bool send_all(int fd, const void* data, size_t size) {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::send(fd, p, size, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    size -= static_cast<size_t>(n);
  }
  return true;
}
bool send_text(int fd, const std::string& s) { return send_all(fd, s.data(), s.size()); }

void send_status(int fd, const std::string& status, const std::string& body) {
  send_text(fd, "HTTP/1.0 " + status + "\r\nContent-Type: text/plain\r\nContent-Length: " +
                    std::to_string(body.size()) + "\r\nConnection: close\r\n\r\n" + body);
}

/// The request line's path ("GET /x HTTP/1.1" -> "/x", without a query); empty when the request
/// is not a GET or is not complete by `deadline` (however slowly bytes keep arriving).
std::string read_get_path(int fd, std::chrono::steady_clock::time_point deadline, bool* not_get, bool* incomplete) {
  std::string request;
  char buf[1024];
  while (request.find("\r\n\r\n") == std::string::npos && request.find("\n\n") == std::string::npos &&
         request.size() < 8192) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) break;
    pollfd p{fd, POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(left.count()) + 1);
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) break;
    const ssize_t n = ::recv(fd, buf, sizeof buf, MSG_DONTWAIT);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (n <= 0) break;
    request.append(buf, static_cast<size_t>(n));
  }
  *incomplete = request.find('\n') == std::string::npos;  // not even a request line by the deadline
  const size_t line_end = request.find_first_of("\r\n");
  const std::string line = request.substr(0, line_end);
  *not_get = line.rfind("GET ", 0) != 0;
  if (*not_get) return "";
  const size_t end = line.find(' ', 4);
  std::string path = line.substr(4, end == std::string::npos ? std::string::npos : end - 4);
  if (const size_t q = path.find('?'); q != std::string::npos) path.resize(q);
  return path;
}

}  // namespace

void parse_host_port(const std::string& text, std::string& host, int& port) {
  const size_t colon = text.rfind(':');
  const std::string what = "--http " + text + ": expected HOST:PORT, e.g. 127.0.0.1:8090";
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size()) throw std::runtime_error(what);
  host = text.substr(0, colon);
  const std::string digits = text.substr(colon + 1);
  if (digits.size() > 5 || digits.find_first_not_of("0123456789") != std::string::npos) throw std::runtime_error(what);
  port = std::stoi(digits);
  if (port > 65535) throw std::runtime_error("--http " + text + ": port must be 0..65535");
}

bool is_loopback_host(const std::string& host) {
  if (host == "localhost") return true;
  in_addr address{};
  return ::inet_pton(AF_INET, host.c_str(), &address) == 1 && (ntohl(address.s_addr) >> 24) == 127;
}

MjpegServer::MjpegServer(const std::string& host_port) {
  int port = 0;
  parse_host_port(host_port, host_, port);
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
  addrinfo* found = nullptr;
  if (const int rc = ::getaddrinfo(host_.c_str(), std::to_string(port).c_str(), &hints, &found); rc != 0) {
    throw std::runtime_error("--http " + host_port + ": cannot resolve " + host_ + ": " + ::gai_strerror(rc));
  }
  std::unique_ptr<addrinfo, decltype(&::freeaddrinfo)> guard(found, &::freeaddrinfo);
  listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0) throw std::runtime_error("--http " + host_port + ": socket: " + errno_text(errno));
  const int one = 1;
  ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (::bind(listen_fd_, found->ai_addr, found->ai_addrlen) != 0 || ::listen(listen_fd_, 16) != 0) {
    const int e = errno;
    ::close(listen_fd_);
    throw std::runtime_error("--http " + host_port + ": cannot listen: " + errno_text(e));
  }
  sockaddr_in bound{};
  socklen_t len = sizeof bound;
  ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&bound), &len);
  port_ = ntohs(bound.sin_port);
  if (::pipe2(wake_pipe_, O_CLOEXEC) != 0) {
    const int e = errno;
    ::close(listen_fd_);
    throw std::runtime_error("--http: pipe: " + errno_text(e));
  }
  acceptor_ = std::thread([this] { accept_loop(); });
}

MjpegServer::~MjpegServer() { stop(); }

void MjpegServer::publish(std::vector<uint8_t> jpeg) {
  {
    std::lock_guard lock(mutex_);
    jpeg_ = std::make_shared<const std::vector<uint8_t>>(std::move(jpeg));
    ++sequence_;
  }
  changed_.notify_all();
}

void MjpegServer::stop() {
  {
    std::lock_guard lock(mutex_);
    if (stopping_ && !acceptor_.joinable()) return;
    stopping_ = true;
    for (Client& c : clients_) ::shutdown(c.fd, SHUT_RDWR);  // wakes a blocked recv or send
  }
  changed_.notify_all();
  if (acceptor_.joinable()) {
    const char byte = 0;
    [[maybe_unused]] const ssize_t n = ::write(wake_pipe_[1], &byte, 1);
    acceptor_.join();
  }
  for (Client& c : clients_) {  // the acceptor has ended: no one else touches the list
    if (c.thread.joinable()) c.thread.join();
    ::close(c.fd);
  }
  clients_.clear();
  for (int* fd : {&listen_fd_, &wake_pipe_[0], &wake_pipe_[1]}) {
    if (*fd >= 0) ::close(*fd);
    *fd = -1;
  }
}

void MjpegServer::accept_loop() {
  for (;;) {
    pollfd fds[2] = {{listen_fd_, POLLIN, 0}, {wake_pipe_[0], POLLIN, 0}};
    if (::poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      return;
    }
    if (fds[1].revents != 0) return;
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
    if (fd < 0) continue;
    const timeval timeout{5, 0};  // a client that sends no request or reads nothing is dropped
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
    ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &timeout, sizeof timeout);
    std::lock_guard lock(mutex_);
    for (auto it = clients_.begin(); it != clients_.end();) {  // reap the finished ones
      if (it->done) {
        it->thread.join();
        ::close(it->fd);
        it = clients_.erase(it);
      } else {
        ++it;
      }
    }
    size_t active = 0;
    Client* oldest_requesting = nullptr;
    for (Client& c : clients_) {
      if (c.evicted) continue;
      ++active;
      if (!oldest_requesting && c.requesting) oldest_requesting = &c;
    }
    if (active >= static_cast<size_t>(kMaxClients) && oldest_requesting &&
        clients_.size() < 2 * static_cast<size_t>(kMaxClients)) {
      // Every slot taken: a client still sending its request (a slow or hostile one; a browser's
      // takes milliseconds) makes room for the new one. Its thread sees the shutdown and ends.
      ::shutdown(oldest_requesting->fd, SHUT_RDWR);
      oldest_requesting->evicted = true;
      --active;
    }
    if (stopping_ || active >= static_cast<size_t>(kMaxClients)) {
      send_status(fd, "503 Service Unavailable", "too many viewers\n");
      ::close(fd);
      continue;
    }
    Client& c = clients_.emplace_back();
    c.fd = fd;
    try {
      c.thread = std::thread([this, client = &c] { serve(client); });
    } catch (const std::system_error&) {
      // No thread for it (a pids limit, an address-space limit): this client is refused and the
      // viewer goes on.
      clients_.pop_back();
      send_status(fd, "503 Service Unavailable", "cannot serve another viewer now\n");
      ::close(fd);
    }
  }
}

void MjpegServer::serve(Client* client) {
  const int fd = client->fd;
  bool not_get = false, incomplete = false;
  const std::string path = read_get_path(
      fd, std::chrono::steady_clock::now() + std::chrono::milliseconds(kRequestDeadlineMs), &not_get, &incomplete);
  client->requesting = false;
  if (incomplete) {
    send_status(fd, "408 Request Timeout", "the request was not complete within 2 s\n");
  } else if (not_get) {
    send_status(fd, "405 Method Not Allowed", "only GET\n");
  } else if (path == "/" || path == "/stream") {
    stream(fd);
  } else if (path == "/frame.jpg") {
    std::shared_ptr<const std::vector<uint8_t>> jpeg;
    {
      std::lock_guard lock(mutex_);
      jpeg = jpeg_;
    }
    if (!jpeg) {
      send_status(fd, "503 Service Unavailable", "no image yet\n");
    } else if (send_text(fd, "HTTP/1.0 200 OK\r\nContent-Type: image/jpeg\r\nContent-Length: " +
                                 std::to_string(jpeg->size()) +
                                 "\r\nCache-Control: no-cache\r\nConnection: close\r\n\r\n")) {
      send_all(fd, jpeg->data(), jpeg->size());
    }
  } else {
    send_status(fd, "404 Not Found", "not found: GET / or /stream (MJPEG) or /frame.jpg\n");
  }
  ::shutdown(fd, SHUT_WR);
  client->done = true;
}

bool MjpegServer::stream(int fd) {
  if (!send_text(fd, std::string("HTTP/1.0 200 OK\r\nContent-Type: multipart/x-mixed-replace; boundary=") + kBoundary +
                         "\r\nCache-Control: no-cache\r\nConnection: close\r\n\r\n")) {
    return false;
  }
  uint64_t sent = 0;
  for (;;) {
    std::shared_ptr<const std::vector<uint8_t>> jpeg;
    {
      std::unique_lock lock(mutex_);
      changed_.wait(lock, [&] { return stopping_ || (jpeg_ && sequence_ != sent); });
      if (stopping_) return true;
      jpeg = jpeg_;
      sent = sequence_;
    }
    const std::string head = std::string("--") + kBoundary +
                             "\r\nContent-Type: image/jpeg\r\nContent-Length: " + std::to_string(jpeg->size()) +
                             "\r\n\r\n";
    if (!send_text(fd, head) || !send_all(fd, jpeg->data(), jpeg->size()) || !send_text(fd, "\r\n")) return false;
  }
}

}  // namespace ropetrack::offline
