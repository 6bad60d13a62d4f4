#include "tcestd/can/socketcan.hpp"

#include <libsocketcan.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/netlink.h>
#include <linux/can/raw.h>
#include <linux/if_link.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

namespace tcestd::can {
namespace {

// Error classes that change what the daemon reports. BUSERROR and PROT are left out: a
// disturbed bus can raise them for every frame (error.h: "may flood!"), and the state they
// lead to arrives as CRTL/BUSOFF anyway.
constexpr can_err_mask_t kErrMask = CAN_ERR_TX_TIMEOUT | CAN_ERR_CRTL | CAN_ERR_TRX | CAN_ERR_ACK |
                                    CAN_ERR_BUSOFF | CAN_ERR_RESTARTED | CAN_ERR_CNT;

IoStatus status_of(int e) {
  switch (e) {
    case EAGAIN:
      return IoStatus::kWouldBlock;
    case ENOBUFS:
      return IoStatus::kNoBuffer;
    case ENETDOWN:
      return IoStatus::kDown;
    case ENODEV:
    case ENXIO:
      return IoStatus::kNoDevice;
    default:
      return IoStatus::kError;
  }
}

}  // namespace

CanSocket::~CanSocket() {
  close();
}

CanSocket::CanSocket(CanSocket&& o) noexcept
    : fd_(o.fd_), ifindex_(o.ifindex_), fd_frames_(o.fd_frames_), errno_(o.errno_) {
  std::memcpy(ifname_, o.ifname_, sizeof ifname_);
  o.fd_ = -1;
}

CanSocket& CanSocket::operator=(CanSocket&& o) noexcept {
  if (this != &o) {
    close();
    fd_ = o.fd_;
    ifindex_ = o.ifindex_;
    fd_frames_ = o.fd_frames_;
    errno_ = o.errno_;
    std::memcpy(ifname_, o.ifname_, sizeof ifname_);
    o.fd_ = -1;
  }
  return *this;
}

void CanSocket::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

CanSocket CanSocket::open(const SocketOptions& o, int& err, const char*& step) {
  CanSocket s;
  err = 0;
  auto fail = [&](const char* what) {
    err = errno;
    step = what;
    s.close();
    return std::move(s);
  };
  std::memcpy(s.ifname_, o.interface, sizeof s.ifname_);
  s.ifname_[sizeof s.ifname_ - 1] = '\0';
  s.fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (s.fd_ < 0) return fail("socket(PF_CAN, SOCK_RAW, CAN_RAW)");

  ifreq ifr{};
  std::memcpy(ifr.ifr_name, s.ifname_, sizeof ifr.ifr_name);
  if (::ioctl(s.fd_, SIOCGIFINDEX, &ifr) < 0) return fail("ioctl(SIOCGIFINDEX)");
  s.ifindex_ = ifr.ifr_ifindex;

  // Exact-ID filters: the mask includes EFF and RTR so that 0x123 does not also accept
  // the extended 0x00000123 or a remote request (docs/live.md "Start and stop", step 3).
  // On the stack: the loop re-opens sockets when an interface returns, and must not
  // allocate doing so.
  if (o.filter_keys.size() > kMaxFilters) {
    errno = EINVAL;
    return fail("too many filters (at most 512)");
  }
  std::array<can_filter, kMaxFilters> filters{};
  std::size_t n = 0;
  for (std::uint32_t key : o.filter_keys) {
    const bool ext = (key & 0x80000000u) != 0;
    can_filter& f = filters[n++];
    f.can_id = ext ? ((key & CAN_EFF_MASK) | CAN_EFF_FLAG) : (key & CAN_SFF_MASK);
    f.can_mask = (ext ? CAN_EFF_MASK : CAN_SFF_MASK) | CAN_EFF_FLAG | CAN_RTR_FLAG;
  }
  if (::setsockopt(s.fd_, SOL_CAN_RAW, CAN_RAW_FILTER, n == 0 ? nullptr : filters.data(),
                   static_cast<socklen_t>(n * sizeof(can_filter))) < 0)
    return fail("setsockopt(CAN_RAW_FILTER)");
  const can_err_mask_t mask = o.error_frames ? kErrMask : 0;
  if (::setsockopt(s.fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof mask) < 0)
    return fail("setsockopt(CAN_RAW_ERR_FILTER)");
  if (o.fd) {
    const int on = 1;
    if (::setsockopt(s.fd_, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) < 0)
      return fail("setsockopt(CAN_RAW_FD_FRAMES)");
    s.fd_frames_ = true;
  }
  const int on = 1;
  if (::setsockopt(s.fd_, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) < 0)
    return fail("setsockopt(SO_TIMESTAMPNS)");
  if (::setsockopt(s.fd_, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on) < 0)
    return fail("setsockopt(SO_RXQ_OVFL)");
  if (o.receive_buffer > 0 &&
      ::setsockopt(s.fd_, SOL_SOCKET, SO_RCVBUF, &o.receive_buffer, sizeof o.receive_buffer) < 0)
    return fail("setsockopt(SO_RCVBUF)");

  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = s.ifindex_;
  if (::bind(s.fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) return fail("bind");
  return s;
}

IoStatus CanSocket::receive(Frame& f, RxMeta& meta) {
  canfd_frame cf{};
  // Room for both control messages; aligned as cmsghdr requires.
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t))];
  iovec iov{&cf, sizeof cf};
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;
  const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
  if (n < 0) {
    errno_ = errno;
    if (errno_ == EINTR) return IoStatus::kWouldBlock;
    return status_of(errno_);
  }
  // Classic and FD frames are told apart by size (can.rst); anything else is not a frame.
  const bool is_fd = n == static_cast<ssize_t>(CANFD_MTU);
  if (!is_fd && n != static_cast<ssize_t>(CAN_MTU)) {
    errno_ = EPROTO;
    return IoStatus::kError;
  }
  meta = RxMeta{};
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level != SOL_SOCKET) continue;
    if (c->cmsg_type == SO_TIMESTAMPNS) {
      timespec ts{};
      std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
      meta.realtime_ns = std::int64_t(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
      meta.has_time = true;
    } else if (c->cmsg_type == SO_RXQ_OVFL) {
      std::memcpy(&meta.dropped, CMSG_DATA(c), sizeof meta.dropped);
      meta.has_dropped = true;
    }
  }
  f = Frame{};
  f.fd = is_fd;
  if (cf.can_id & CAN_ERR_FLAG) {
    f.kind = FrameKind::kError;
    f.id = cf.can_id & CAN_ERR_MASK;
    f.extended = true;
  } else {
    f.kind = (cf.can_id & CAN_RTR_FLAG) ? FrameKind::kRemote : FrameKind::kData;
    f.extended = (cf.can_id & CAN_EFF_FLAG) != 0;
    f.id = cf.can_id & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
  }
  const std::uint8_t max = is_fd ? kFdMaxLen : kClassicMaxLen;
  f.len = cf.len > max ? max : cf.len;
  if (is_fd) f.fd_flags = static_cast<std::uint8_t>((cf.flags & (CANFD_BRS | CANFD_ESI)) | kFdFdf);
  if (!is_fd) {
    // struct can_frame's len8_dlc sits where canfd_frame has flags.
    const auto* cc = reinterpret_cast<const can_frame*>(&cf);
    if (cc->len == 8 && cc->len8_dlc > 8 && cc->len8_dlc <= 15) f.raw_dlc = cc->len8_dlc;
  }
  std::memcpy(f.data.data(), cf.data, f.len);
  return IoStatus::kOk;
}

IoStatus CanSocket::send(const Frame& f) {
  canfd_frame cf{};
  cf.can_id = f.extended ? ((f.id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (f.id & CAN_SFF_MASK);
  if (f.kind == FrameKind::kRemote) cf.can_id |= CAN_RTR_FLAG;
  const bool as_fd = f.fd && fd_frames_;
  const std::uint8_t max = as_fd ? kFdMaxLen : kClassicMaxLen;
  cf.len = f.len > max ? max : f.len;
  if (as_fd) cf.flags = f.fd_flags & (CANFD_BRS | CANFD_ESI);
  std::memcpy(cf.data, f.data.data(), cf.len);
  const std::size_t size = as_fd ? CANFD_MTU : CAN_MTU;
  const ssize_t n = ::send(fd_, &cf, size, MSG_DONTWAIT);
  if (n == static_cast<ssize_t>(size)) return IoStatus::kOk;
  errno_ = n < 0 ? errno : EIO;
  if (errno_ == EINTR) return IoStatus::kWouldBlock;
  return status_of(errno_);
}

LinkState CanSocket::link_state() const {
  return query_link(fd_, ifname_);
}

LinkState query_link(int fd, const char* ifname) {
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, ifname, sizeof ifr.ifr_name - 1);
  if (::ioctl(fd, SIOCGIFFLAGS, &ifr) < 0)
    return errno == ENODEV ? LinkState::kAbsent : LinkState::kError;
  return (ifr.ifr_flags & IFF_UP) ? LinkState::kUp : LinkState::kDown;
}

void query_controller(const char* ifname, ControllerInfo& info) {
  info = ControllerInfo{};
  int state = 0;
  if (::can_get_state(ifname, &state) != 0) return;  // vcan: no CAN netlink attributes
  info.supported = true;
  switch (state) {
    case CAN_STATE_ERROR_ACTIVE:
      info.state = BusState::kErrorActive;
      break;
    case CAN_STATE_ERROR_WARNING:
      info.state = BusState::kErrorWarning;
      break;
    case CAN_STATE_ERROR_PASSIVE:
      info.state = BusState::kErrorPassive;
      break;
    case CAN_STATE_BUS_OFF:
      info.state = BusState::kBusOff;
      break;
    default:
      info.state = BusState::kStopped;
      break;
  }
  can_berr_counter bc{};
  if (::can_get_berr_counter(ifname, &bc) == 0) {
    info.tx_errors = bc.txerr;
    info.rx_errors = bc.rxerr;
  }
  can_device_stats ds{};
  if (::can_get_device_stats(ifname, &ds) == 0) {
    info.bus_off = ds.bus_off;
    info.restarts = ds.restarts;
    info.error_passive = ds.error_passive;
  }
  rtnl_link_stats64 ls{};
  if (::can_get_link_stats(ifname, &ls) == 0) {
    info.rx_dropped = ls.rx_dropped;
    info.rx_over_errors = ls.rx_over_errors;
  }
  __u32 ms = 0;
  if (::can_get_restart_ms(ifname, &ms) == 0) info.restart_ms = ms;
}

bool restart_controller(const char* ifname) {
  return ::can_do_restart(ifname) == 0;
}

}  // namespace tcestd::can
