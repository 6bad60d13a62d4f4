#include <zlib.h>
#include <catch2/catch.hpp>

#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "tcestd/can/blf_log.hpp"

using namespace tcestd::can;

namespace {

using Bytes = std::vector<std::uint8_t>;

void put(Bytes& b, std::uint64_t v, int n) {
  for (int k = 0; k < n; ++k)
    b.push_back(k < 8 ? static_cast<std::uint8_t>(v >> (8 * k)) : std::uint8_t{0});
}

// Objects laid out as python-can's BLFWriter and Vector's tools write them (blf_log.hpp).
Bytes object(std::uint32_t type, const Bytes& body, std::uint64_t time, int version = 1,
             std::uint32_t time_flags = 2) {
  const std::uint16_t hsize = version == 2 ? 40 : 32;
  Bytes o = {'L', 'O', 'B', 'J'};
  put(o, hsize, 2);
  put(o, static_cast<std::uint64_t>(version), 2);
  put(o, hsize + body.size(), 4);
  put(o, type, 4);
  put(o, time_flags, 4);
  if (version == 2) {
    put(o, 0, 2);  // time status, reserved
    put(o, 0, 2);  // object version
    put(o, time, 8);
    put(o, 0, 8);  // original time
  } else {
    put(o, 0, 2);  // client index
    put(o, 0, 2);  // object version
    put(o, time, 8);
  }
  o.insert(o.end(), body.begin(), body.end());
  o.resize(o.size() + o.size() % 4);
  return o;
}

Bytes can_message(std::uint16_t channel, std::uint8_t flags, std::uint8_t dlc, std::uint32_t id,
                  const Bytes& data) {
  Bytes b;
  put(b, channel, 2);
  b.push_back(flags);
  b.push_back(dlc);
  put(b, id, 4);
  Bytes d = data;
  d.resize(8);
  b.insert(b.end(), d.begin(), d.end());
  return b;
}

Bytes can_fd_message(std::uint16_t channel, std::uint8_t fd_flags, std::uint8_t dlc,
                     std::uint32_t id, const Bytes& data) {
  Bytes b;
  put(b, channel, 2);
  b.push_back(0);
  b.push_back(dlc);
  put(b, id, 4);
  put(b, 0, 4);    // frame length
  b.push_back(0);  // bit count
  b.push_back(fd_flags);
  b.push_back(static_cast<std::uint8_t>(data.size()));
  put(b, 0, 5);
  Bytes d = data;
  d.resize(64);
  b.insert(b.end(), d.begin(), d.end());
  return b;
}

Bytes can_fd_message64(std::uint8_t channel, std::uint32_t flags, std::uint8_t dlc,
                       std::uint32_t id, const Bytes& data) {
  Bytes b;
  b.push_back(channel);
  b.push_back(dlc);
  b.push_back(static_cast<std::uint8_t>(data.size()));
  b.push_back(0);
  put(b, id, 4);
  put(b, 0, 4);  // frame length
  put(b, flags, 4);
  put(b, 0, 20);   // bit timing and offsets
  put(b, 0, 2);    // bit count
  b.push_back(0);  // direction
  b.push_back(0);  // extended data offset
  put(b, 0, 4);    // CRC
  b.insert(b.end(), data.begin(), data.end());
  return b;
}

Bytes can_error_ext(std::uint16_t channel, std::uint8_t dlc, std::uint32_t id, const Bytes& data) {
  Bytes b;
  put(b, channel, 2);
  put(b, 0, 2);
  put(b, 0, 4);
  b.push_back(0);
  b.push_back(0);
  b.push_back(dlc);
  b.push_back(0);
  put(b, 0, 4);
  put(b, id, 4);
  put(b, 0, 4);
  Bytes d = data;
  d.resize(8);
  b.insert(b.end(), d.begin(), d.end());
  return b;
}

Bytes container(const Bytes& inner, int method = 2) {
  Bytes data = inner;
  if (method == 2) {
    uLongf n = compressBound(static_cast<uLong>(inner.size()));
    data.resize(n);
    REQUIRE(compress2(data.data(), &n, inner.data(), static_cast<uLong>(inner.size()), 6) == Z_OK);
    data.resize(n);
  }
  Bytes c = {'L', 'O', 'B', 'J'};
  put(c, 16, 2);
  put(c, 1, 2);
  put(c, 32 + data.size(), 4);
  put(c, blf::kLogContainer, 4);
  put(c, static_cast<std::uint64_t>(method), 2);
  put(c, 0, 6);
  put(c, inner.size(), 4);
  put(c, 0, 4);
  c.insert(c.end(), data.begin(), data.end());
  c.resize(c.size() + c.size() % 4);
  return c;
}

Bytes file_header() {
  Bytes h = {'L', 'O', 'G', 'G'};
  put(h, blf::kFileHeaderSize, 4);
  put(h, 0x05000000, 4);  // application 5, its version
  put(h, 0x01080602, 4);  // format version
  put(h, 0, 8);           // file size
  put(h, 0, 8);           // uncompressed size
  put(h, 0, 4);           // objects
  put(h, 0, 4);           // objects read
  for (int v : {2026, 12, 4, 24, 15, 56, 1, 123})
    put(h, static_cast<std::uint64_t>(v), 2);                                              // start
  for (int v : {2026, 12, 4, 24, 15, 57, 1, 0}) put(h, static_cast<std::uint64_t>(v), 2);  // stop
  h.resize(blf::kFileHeaderSize);
  return h;
}

Bytes cat(std::initializer_list<Bytes> parts) {
  Bytes out;
  for (const Bytes& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

struct Event {
  BlfStatus status;
  BlfRecord record;
  std::string reason;
  std::uint64_t offset = 0;
  std::int64_t inner = -1;
};

// Everything the reader gives for `file`, handed over in pieces of at most `piece` bytes.
struct Totals {
  std::uint64_t containers = 0, objects = 0;
};

std::vector<Event> read_all(const Bytes& file, std::size_t piece = 1 << 20,
                            BlfSystemTime* start = nullptr, Totals* totals = nullptr) {
  BlfReader reader;
  std::vector<Event> events;
  std::size_t pos = 0;
  bool ended = false;
  for (int guard = 0; guard < 10'000'000 && !ended; ++guard) {
    Event e;
    e.status = reader.next(e.record);
    if (e.status == BlfStatus::kNeedInput) {
      if (pos == file.size()) {
        reader.finish();
        continue;
      }
      const std::size_t n = std::min(piece, file.size() - pos);
      reader.feed(file.data() + pos, n);
      pos += n;
      continue;
    }
    if (e.status == BlfStatus::kEnd) {
      ended = true;
      break;
    }
    if (e.status == BlfStatus::kError) {
      e.reason = reader.error_reason();
      e.offset = reader.error_offset();
      e.inner = reader.error_inner_offset();
    }
    events.push_back(e);
  }
  REQUIRE(ended);
  if (start) *start = reader.start_time();
  if (totals) *totals = Totals{reader.containers(), reader.objects()};
  return events;
}

std::vector<Event> errors(const std::vector<Event>& ev) {
  std::vector<Event> out;
  for (const Event& e : ev)
    if (e.status == BlfStatus::kError) out.push_back(e);
  return out;
}

std::size_t count(const std::vector<Event>& ev, BlfStatus s) {
  std::size_t n = 0;
  for (const Event& e : ev) n += e.status == s;
  return n;
}

Bytes some_objects() {
  return cat(
      {object(blf::kCanMessage, can_message(1, 0, 8, 0x1A0, {1, 2, 3, 4, 5, 6, 7, 8}), 660'000),
       object(blf::kCanMessage2, can_message(2, 0x80, 4, 0x123, {}), 1'000'000),
       object(blf::kCanFdMessage, can_fd_message(1, 0x3, 9, 0x80001234, Bytes(12, 0xAB)),
              2'000'000),
       object(96, Bytes(40, 0), 2'500'000),  // a global marker: skipped
       object(blf::kCanFdMessage64, can_fd_message64(3, 0x5000, 15, 0x7FF, Bytes(64, 0x5A)), 300, 2,
              1),
       object(blf::kCanErrorExt, can_error_ext(1, 8, 0x20000004, {0, 4, 0, 0, 0, 0, 0, 0}),
              4'000'000)});
}

void check_some_objects(const std::vector<Event>& ev) {
  REQUIRE(ev.size() == 6);
  REQUIRE(errors(ev).empty());
  const Frame& a = ev[0].record.frame;
  REQUIRE(ev[0].status == BlfStatus::kFrame);
  REQUIRE(ev[0].record.time_ns == 660'000);
  REQUIRE(ev[0].record.channel == 1);
  REQUIRE(a.id == 0x1A0);
  REQUIRE_FALSE(a.extended);
  REQUIRE(a.len == 8);
  REQUIRE(a.data[7] == 8);
  const Frame& b = ev[1].record.frame;
  REQUIRE(ev[1].record.channel == 2);
  REQUIRE(b.kind == FrameKind::kRemote);
  REQUIRE(b.len == 4);
  const Frame& c = ev[2].record.frame;
  REQUIRE(c.fd);
  REQUIRE(c.extended);
  REQUIRE(c.id == 0x1234);
  REQUIRE(c.len == 12);
  REQUIRE(c.fd_flags == kFdBrs);
  REQUIRE(c.data[11] == 0xAB);
  REQUIRE(ev[3].status == BlfStatus::kSkipped);
  REQUIRE(ev[3].record.object_type == 96);
  const Frame& d = ev[4].record.frame;
  REQUIRE(ev[4].record.time_ns == 3'000'000);  // 300 units of 10 us, header version 2
  REQUIRE(ev[4].record.channel == 3);
  REQUIRE(d.fd);
  REQUIRE(d.len == 64);
  REQUIRE(d.fd_flags == kFdEsi);
  REQUIRE(d.data[63] == 0x5A);
  const Frame& e = ev[5].record.frame;
  REQUIRE(e.kind == FrameKind::kError);
  REQUIRE(e.id == 0x4);
  REQUIRE(e.data[1] == 4);
}

}  // namespace

TEST_CASE("every decoded object type, in a zlib container", "[blf]") {
  BlfSystemTime start;
  const std::vector<Event> ev =
      read_all(cat({file_header(), container(some_objects())}), 1 << 20, &start);
  check_some_objects(ev);
  REQUIRE(start.year == 2026);
  REQUIRE(start.month == 12);
  REQUIRE(start.day == 24);
  REQUIRE(start.hour == 15);
  REQUIRE(start.second == 1);
  REQUIRE(start.milliseconds == 123);
}

TEST_CASE("the same objects whatever the pieces the file comes in", "[blf]") {
  const Bytes inner = some_objects();
  // Objects split across containers (as python-can splits at 128 KiB), one stored, one
  // object outside any container.
  const std::size_t cut = 50;
  const Bytes file = cat({file_header(), container(Bytes(inner.begin(), inner.begin() + cut)),
                          container(Bytes(inner.begin() + cut, inner.end() - 80), 0),
                          container(Bytes(inner.end() - 80, inner.end()))});
  for (std::size_t piece :
       {std::size_t{1}, std::size_t{3}, std::size_t{64}, std::size_t{1} << 20}) {
    Totals totals;
    check_some_objects(read_all(file, piece, nullptr, &totals));
    REQUIRE(totals.containers == 3);
    REQUIRE(totals.objects == 6);
  }
  const Bytes top =
      cat({file_header(), object(blf::kCanMessage, can_message(1, 0, 1, 0x10, {9}), 5)});
  const std::vector<Event> ev = read_all(top, 7);
  REQUIRE(ev.size() == 1);
  REQUIRE(ev[0].record.frame.id == 0x10);
  REQUIRE(ev[0].record.frame.data[0] == 9);
}

TEST_CASE("classic frames in CAN FD objects and raw DLCs", "[blf]") {
  const Bytes inner = cat({object(blf::kCanFdMessage, can_fd_message(1, 0, 3, 0x100, {1, 2, 3}), 1),
                           object(blf::kCanFdMessage64, can_fd_message64(1, 0x10, 2, 0x101, {}), 2),
                           object(blf::kCanMessage, can_message(1, 0, 12, 0x102, Bytes(8, 1)), 3)});
  const std::vector<Event> ev = read_all(cat({file_header(), container(inner)}));
  REQUIRE(ev.size() == 3);
  REQUIRE_FALSE(ev[0].record.frame.fd);
  REQUIRE(ev[0].record.frame.len == 3);
  REQUIRE(ev[1].record.frame.kind == FrameKind::kRemote);
  REQUIRE(ev[1].record.frame.len == 2);
  REQUIRE(ev[2].record.frame.len == 8);
  REQUIRE(ev[2].record.frame.raw_dlc == 12);
}

TEST_CASE("each malformed object is reported where it is, and the reading goes on", "[blf]") {
  const Bytes good = object(blf::kCanMessage, can_message(1, 0, 1, 0x55, {0x55}), 10);
  struct Case {
    const char* name;
    Bytes bad;
    const char* reason_part;
  };
  Bytes bad_version = good;
  bad_version[6] = 3;
  Bytes bad_flags = good;
  bad_flags[16] = 4;
  Bytes small = good;
  small[8] = 8;  // object size 8 < header 32
  const Case cases[] = {
      {"bad signature", Bytes{'J', 'U', 'N', 'K'}, "'LOBJ'"},
      {"size below header", small, "smaller than its header"},
      {"header version", bad_version, "header version"},
      {"time unit", bad_flags, "time unit"},
      {"DLC above 15", object(blf::kCanMessage, can_message(1, 0, 16, 1, {}), 1), "DLC above 15"},
      {"channel 0", object(blf::kCanMessage, can_message(0, 0, 1, 1, {}), 1), "channel 0"},
      {"FD remote", object(blf::kCanFdMessage64, can_fd_message64(1, 0x1010, 2, 1, {1, 2}), 1),
       "cannot be a remote"},
      {"FD too few bytes", object(blf::kCanFdMessage, can_fd_message(1, 1, 9, 1, Bytes(8, 0)), 1),
       "fewer valid data bytes"},
      {"FD64 too few bytes",
       object(blf::kCanFdMessage64, can_fd_message64(1, 0x1000, 9, 1, Bytes(8, 0)), 1),
       "fewer valid data bytes"},
      {"too short for type", object(blf::kCanFdMessage, Bytes(20, 0), 1), "too short for its type"},
      {"nested container", container(Bytes{}), "inside a log container"},
      {"time overflow", object(blf::kCanMessage, can_message(1, 0, 0, 1, {}), ~0ull, 1, 1),
       "beyond 292 years"},
  };
  for (const Case& c : cases) {
    INFO(c.name);
    const Bytes inner = cat({good, c.bad, good});
    const std::vector<Event> ev = read_all(cat({file_header(), container(inner)}));
    const std::vector<Event> err = errors(ev);
    REQUIRE(err.size() == 1);
    INFO(err[0].reason);
    REQUIRE(err[0].reason.find(c.reason_part) != std::string::npos);
    REQUIRE(err[0].offset == blf::kFileHeaderSize);  // the container
    REQUIRE(err[0].inner == static_cast<std::int64_t>(good.size()));
    REQUIRE(count(ev, BlfStatus::kFrame) == 2);  // the good objects on both sides
  }
}

TEST_CASE("malformed files and containers", "[blf]") {
  const Bytes good = object(blf::kCanMessage, can_message(1, 0, 1, 0x55, {0x55}), 10);
  const Bytes ok = container(good);

  SECTION("not a BLF file") {
    Bytes h = file_header();
    h[0] = 'X';
    const auto err = errors(read_all(cat({h, ok})));
    REQUIRE(err.size() == 1);
    REQUIRE(err[0].reason.find("'LOGG'") != std::string::npos);
  }
  SECTION("a short file header") {
    const Bytes h = file_header();
    const auto err = errors(read_all(Bytes(h.begin(), h.begin() + 100)));
    REQUIRE(err.size() == 1);
    REQUIRE(err[0].reason.find("inside the file header") != std::string::npos);
  }
  SECTION("junk between containers is searched past") {
    const std::vector<Event> ev = read_all(cat({file_header(), ok, Bytes{1, 2, 3, 4, 5}, ok}));
    const auto err = errors(ev);
    REQUIRE(err.size() == 1);
    REQUIRE(err[0].offset == blf::kFileHeaderSize + ok.size());
    REQUIRE(err[0].inner == -1);
    REQUIRE(count(ev, BlfStatus::kFrame) == 2);
  }
  SECTION("corrupt zlib data") {
    Bytes bad = ok;
    for (std::size_t k = 32; k < bad.size(); ++k) bad[k] ^= 0x5A;
    const std::vector<Event> ev = read_all(cat({file_header(), bad, ok}));
    const auto err = errors(ev);
    REQUIRE(err.size() == 1);
    REQUIRE(err[0].reason.find("zlib") != std::string::npos);
    REQUIRE(err[0].offset == blf::kFileHeaderSize);
    REQUIRE(count(ev, BlfStatus::kFrame) == 1);
  }
  SECTION("unknown compression") {
    Bytes bad = ok;
    bad[16] = 7;
    const std::vector<Event> ev = read_all(cat({file_header(), bad, ok}));
    REQUIRE(errors(ev).size() == 1);
    REQUIRE(errors(ev)[0].reason.find("compression method") != std::string::npos);
    REQUIRE(count(ev, BlfStatus::kFrame) == 1);
  }
  SECTION("a container whose size says otherwise") {
    Bytes bad = ok;
    bad[24] = static_cast<std::uint8_t>(bad[24] + 1);
    const std::vector<Event> ev = read_all(cat({file_header(), bad}));
    REQUIRE(errors(ev).size() == 1);
    REQUIRE(errors(ev)[0].reason.find("another size") != std::string::npos);
    REQUIRE(count(ev, BlfStatus::kFrame) == 1);  // its frames are still read
  }
  SECTION("the file ends inside a container") {
    const Bytes file = cat({file_header(), ok, ok});
    const std::vector<Event> ev = read_all(Bytes(file.begin(), file.end() - 6));
    const auto err = errors(ev);
    REQUIRE(err.size() == 1);
    REQUIRE(err[0].reason.find("ends inside this object") != std::string::npos);
    REQUIRE(err[0].offset == blf::kFileHeaderSize + ok.size());
  }
  SECTION("the last container ends inside an object") {
    const std::vector<Event> ev =
        read_all(cat({file_header(), container(Bytes(good.begin(), good.end() - 4))}));
    const auto err = errors(ev);
    REQUIRE(err.size() == 1);
    REQUIRE(err[0].reason.find("last container ends inside") != std::string::npos);
    REQUIRE(err[0].inner == 0);
  }
  SECTION("the file ends inside an object header") {
    const Bytes file = cat({file_header(), ok});
    const std::vector<Event> ev = read_all(cat({file, Bytes{'L', 'O', 'B', 'J', 16, 0}}));
    REQUIRE(errors(ev).size() == 1);
    REQUIRE(errors(ev)[0].reason.find("inside an object header") != std::string::npos);
    REQUIRE(errors(ev)[0].offset == file.size());
  }
}

TEST_CASE("random bytes after the header never crash and always end", "[blf]") {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    Bytes file = cat({file_header(), container(some_objects())});
    const int flips = 1 + static_cast<int>(rng() % 8);
    for (int k = 0; k < flips; ++k)
      file[blf::kFileHeaderSize + rng() % (file.size() - blf::kFileHeaderSize)] ^=
          static_cast<std::uint8_t>(1 + rng() % 255);
    const std::vector<Event> ev = read_all(file, 1 + rng() % 300);
    for (const Event& e : ev)
      if (e.status == BlfStatus::kFrame) REQUIRE(e.record.frame.len <= kFdMaxLen);
  }
}
