#pragma once
// The sockets a process holds, from /proc: its fd table gives the socket inodes, the socket tables
// of its network namespace (/proc/<pid>/net/...) say what each one is. And the policy the daemon
// must meet (see socket_violations).
#include <dirent.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace security_test {

struct SocketInfo {
  std::string table;  ///< tcp, tcp6, udp, udp6, raw, raw6, unix, netlink, packet
  uint64_t inode = 0;
  std::string local_address;  ///< the table's hex field (tcp/udp/raw), or the unix path ("" if unbound)
  std::string remote_address;
  unsigned state = 0;  ///< tcp/udp "st" (0x0A TCP LISTEN, 0x07 unconnected); unix St
  unsigned local_port = 0;  ///< tcp/udp/raw
  bool listening = false;  ///< TCP LISTEN, or a unix socket with __SO_ACCEPTCON
};

/// Inodes of the sockets in /proc/<pid>/fd.
inline std::set<uint64_t> socket_inodes(int pid) {
  std::set<uint64_t> out;
  const std::string dir = "/proc/" + std::to_string(pid) + "/fd";
  DIR* d = ::opendir(dir.c_str());
  if (!d) return out;
  while (dirent* e = ::readdir(d)) {
    char target[256];
    const ssize_t n = ::readlink((dir + "/" + e->d_name).c_str(), target, sizeof target - 1);
    if (n <= 0) continue;
    target[n] = '\0';
    unsigned long long inode = 0;
    if (std::sscanf(target, "socket:[%llu]", &inode) == 1) out.insert(inode);
  }
  ::closedir(d);
  return out;
}

/// Every socket of the network namespace of `pid`, by inode.
inline std::map<uint64_t, SocketInfo> socket_tables(int pid) {
  std::map<uint64_t, SocketInfo> out;
  const std::string base = "/proc/" + std::to_string(pid) + "/net/";
  for (const std::string table : {"tcp", "tcp6", "udp", "udp6", "raw", "raw6"}) {
    std::ifstream in(base + table);
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
      // sl local_address rem_address st tx:rx tr:when retrnsmt uid timeout inode ...
      std::istringstream f(line);
      std::string sl, local, remote, st, queues, timer, retr, uid, timeout;
      uint64_t inode = 0;
      if (!(f >> sl >> local >> remote >> st >> queues >> timer >> retr >> uid >> timeout >> inode)) continue;
      SocketInfo s;
      s.table = table;
      s.inode = inode;
      s.local_address = local;
      s.remote_address = remote;
      s.state = static_cast<unsigned>(std::stoul(st, nullptr, 16));
      s.local_port = static_cast<unsigned>(std::stoul(local.substr(local.find(':') + 1), nullptr, 16));
      s.listening = (table == "tcp" || table == "tcp6") && s.state == 0x0A;
      out[inode] = s;
    }
  }
  {
    std::ifstream in(base + "unix");
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      // Num RefCount Protocol Flags Type St Inode [Path]
      std::istringstream f(line);
      std::string num, refs, protocol, flags, type, st, path;
      uint64_t inode = 0;
      if (!(f >> num >> refs >> protocol >> flags >> type >> st >> inode)) continue;
      f >> path;
      SocketInfo s;
      s.table = "unix";
      s.inode = inode;
      s.local_address = path;
      s.state = static_cast<unsigned>(std::stoul(st, nullptr, 16));
      s.listening = (std::stoul(flags, nullptr, 16) & 0x10000) != 0;  // __SO_ACCEPTCON
      out[inode] = s;
    }
  }
  for (const std::string table : {"netlink", "packet"}) {
    std::ifstream in(base + table);
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      std::istringstream f(line);
      std::string field, last;
      while (f >> field) last = field;  // the inode is the last column of both tables
      SocketInfo s;
      s.table = table;
      s.inode = std::stoull(last);
      out[s.inode] = s;
    }
  }
  return out;
}

struct SocketPolicy {
  /// LCM's udpm provider is in use: its send socket (UDP, wildcard address, unconnected, a port the
  /// kernel picked from ip_local_port_range when the first datagram went out) is allowed, and a
  /// receive socket bound to the URL's port (LCM makes one only when something subscribes, which
  /// the daemon does not).
  bool udpm = false;
  unsigned lcm_port = 7667;
};

inline std::pair<unsigned, unsigned> ephemeral_port_range() {
  std::ifstream in("/proc/sys/net/ipv4/ip_local_port_range");
  unsigned lo = 32768, hi = 60999;
  in >> lo >> hi;
  return {lo, hi};
}

/// What the process `pid` holds beyond the policy, one line per socket ("" entries never).
/// Always refused: any TCP socket (a LISTEN one above all), UDP over IPv6, raw and packet sockets,
/// netlink sockets, unix sockets that listen or are bound to a path (both accept connections or
/// datagrams from other processes). Allowed: unbound unix sockets (outgoing sd_notify / journal
/// connections) and, with `udpm`, LCM's sockets as described in SocketPolicy.
inline std::vector<std::string> socket_violations(int pid, const SocketPolicy& policy) {
  std::vector<std::string> out;
  const auto tables = socket_tables(pid);
  const auto [port_lo, port_hi] = ephemeral_port_range();
  for (const uint64_t inode : socket_inodes(pid)) {
    const auto it = tables.find(inode);
    const std::string id = "socket inode " + std::to_string(inode);
    if (it == tables.end()) {
      out.push_back(id + ": in none of the tcp/udp/raw/unix/netlink/packet tables");
      continue;
    }
    const SocketInfo& s = it->second;
    const std::string what = id + " (" + s.table + " " + s.local_address + " -> " + s.remote_address + " state " +
                             std::to_string(s.state) + ")";
    if (s.table == "tcp" || s.table == "tcp6") {
      out.push_back(what + (s.listening ? ": TCP LISTEN" : ": a TCP socket"));
    } else if (s.table == "udp") {
      const bool wildcard = s.local_address.rfind("00000000:", 0) == 0;
      const bool send_socket = wildcard && s.state == 0x07 && s.remote_address == "00000000:0000" &&
                               s.local_port >= port_lo && s.local_port <= port_hi;
      const bool receive_socket = s.local_port == policy.lcm_port;
      if (!policy.udpm)
        out.push_back(what + ": a UDP socket without a udpm LCM URL");
      else if (!send_socket && !receive_socket)
        out.push_back(what + ": a UDP socket LCM's udpm provider does not make");
    } else if (s.table == "unix") {
      if (s.listening)
        out.push_back(what + ": a listening unix socket");
      else if (!s.local_address.empty())
        out.push_back(what + ": a unix socket bound to a path");
    } else {
      out.push_back(what + ": a " + s.table + " socket");
    }
  }
  return out;
}

}  // namespace security_test
