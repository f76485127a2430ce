#include "emb/can/socketcan.hpp"

#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <net/if_arp.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace emb::can {

SocketCan::~SocketCan() {
  if (fd_ >= 0) ::close(fd_);
}

std::string SocketCan::open(const std::string& iface, std::uint16_t command_id, std::uint16_t sync_id) {
  if (iface.empty() || iface.size() >= IFNAMSIZ) return "--iface: '" + iface + "' is not a valid interface name";
  fd_ = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd_ < 0) {
    return std::string("cannot open a CAN socket: ") + std::strerror(errno) +
           (errno == EAFNOSUPPORT ? " (this kernel has no CAN support; ci/can-vm-test runs in a VM that has)" : "");
  }
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, iface.c_str(), iface.size() + 1);
  if (::ioctl(fd_, SIOCGIFINDEX, &ifr) < 0) return "--iface: no interface '" + iface + "': " + std::strerror(errno);
  const int index = ifr.ifr_ifindex;
  if (::ioctl(fd_, SIOCGIFHWADDR, &ifr) < 0) return "--iface: cannot query '" + iface + "': " + std::strerror(errno);
  if (ifr.ifr_hwaddr.sa_family != ARPHRD_CAN) return "--iface: '" + iface + "' is not a CAN interface";
  // Only our command id (standard frames, data frames), and every class of error frame.
  can_filter filter[2]{};
  filter[0].can_id = command_id;
  filter[0].can_mask = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
  filter[1] = filter[0];
  if (sync_id != 0) filter[1].can_id = sync_id;
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, filter, sizeof filter) < 0)
    return std::string("CAN_RAW_FILTER: ") + std::strerror(errno);
  const can_err_mask_t err_mask = CAN_ERR_MASK;
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) < 0)
    return std::string("CAN_RAW_ERR_FILTER: ") + std::strerror(errno);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = index;
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0)
    return "--iface: cannot bind to '" + iface + "': " + std::strerror(errno);
  const int flags = ::fcntl(fd_, F_GETFL, 0);
  if (flags < 0 || ::fcntl(fd_, F_SETFL, flags | O_NONBLOCK) < 0)
    return std::string("O_NONBLOCK: ") + std::strerror(errno);
  return {};
}

int SocketCan::receive(RxFrame& out, std::string& error) {
  can_frame cf{};
  const ssize_t n = ::read(fd_, &cf, sizeof cf);
  if (n < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return 0;
    error = std::strerror(errno);
    return -1;
  }
  if (static_cast<std::size_t>(n) != sizeof cf) {
    error = "short read from the CAN socket";
    return -1;
  }
  out = RxFrame{};
  out.error_frame = (cf.can_id & CAN_ERR_FLAG) != 0U;
  out.error_class = cf.can_id & CAN_ERR_MASK;
  out.extended_or_rtr = (cf.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG)) != 0U;
  out.frame.id = static_cast<std::uint16_t>(cf.can_id & CAN_SFF_MASK);
  out.frame.dlc = cf.len > 8 ? 8 : cf.len;
  std::memcpy(out.frame.data, cf.data, 8);
  return 1;
}

bool SocketCan::send(const Frame& f, std::string& error) {
  can_frame cf{};
  cf.can_id = f.id;
  cf.len = f.dlc;
  std::memcpy(cf.data, f.data, 8);
  if (::write(fd_, &cf, sizeof cf) != static_cast<ssize_t>(sizeof cf)) {
    error = std::strerror(errno);
    return false;
  }
  return true;
}

}  // namespace emb::can
