// The BLF reader (blf_log.hpp): the file header, the containers (stored, or inflated with zlib)
// and the stream of objects in and between them. The frames of the objects are blf_object.cpp's.
#include "tcestd/can/blf_log.hpp"

#include <zlib.h>

#include <algorithm>
#include <cstring>
#include <limits>

#include "blf_object.hpp"

namespace tcestd::can {
namespace {

constexpr std::uint8_t kSignature[4] = {'L', 'O', 'B', 'J'};
constexpr std::size_t kBaseHeader = 16;        ///< signature, header size, version, size, type
constexpr std::size_t kContainerInfo = 16;     ///< compression, reserved, uncompressed size
constexpr std::size_t kInnerBuffer = 1 << 16;  ///< inflated bytes read at a time
constexpr std::size_t kMaxObject = 256;        ///< bytes kept of an object tcestd decodes

}  // namespace

using blf::decode_body;
using blf::decodes;
using blf::min_body;
using blf::u16;
using blf::u32;
using blf::u64;

struct BlfReader::State {
  // Where the file's bytes are: the file header, an object's header, a container's
  // description, its compressed or stored data, or bytes to pass over.
  enum class Outer : std::uint8_t {
    kFileHeader,
    kObjectHeader,
    kContainerInfo,
    kInflate,
    kStored,
    kRaw,
    kSkip,
    kDone
  };
  // Where the objects' bytes (from containers, or at the top level) are.
  enum class Inner : std::uint8_t { kHeader, kBody, kSkip };

  // Input handed over by feed().
  const std::uint8_t* in = nullptr;
  std::size_t in_len = 0;
  std::size_t in_pos = 0;
  std::uint64_t file_pos = 0;  ///< file offset of in[in_pos]
  bool finished = false;

  Outer outer = Outer::kFileHeader;
  std::uint8_t head[blf::kFileHeaderSize] = {};  ///< file header, or object header + info
  std::size_t head_have = 0;
  bool outer_resync = false;
  bool head_signed = false;  ///< head starts with "LOBJ"
  Outer after_skip = Outer::kObjectHeader;
  std::uint64_t object_offset = 0;  ///< file offset of the current top-level object
  std::uint32_t header_size = 0;
  std::uint32_t object_size = 0;
  std::uint64_t left = 0;     ///< bytes left of the current outer part (data or skip)
  std::uint32_t padding = 0;  ///< after the current top-level object's data
  std::uint32_t expected_inflated = 0;
  std::uint64_t inflated = 0;  ///< bytes the current container gave so far
  bool stream_end = false;
  z_stream z{};
  bool z_ready = false;
  BlfSystemTime start;

  // Objects' bytes, filled only when empty, so all come from one container.
  std::uint8_t inner[kInnerBuffer];
  std::size_t inner_len = 0;
  std::size_t inner_pos = 0;
  std::uint64_t inner_base = 0;       ///< position of inner[0] in the container's data
  std::uint64_t inner_container = 0;  ///< file offset of the container (or top-level object)
  bool inner_top_level = false;

  Inner istate = Inner::kHeader;
  std::uint8_t obj[kMaxObject] = {};
  std::size_t obj_have = 0;
  std::size_t obj_want = 0;
  std::uint64_t iskip = 0;
  bool inner_resync = false;
  bool obj_signed = false;          ///< obj starts with "LOBJ"
  std::uint64_t obj_container = 0;  ///< where the current object starts
  std::int64_t obj_inner = -1;

  const char* pending = nullptr;  ///< an error of the container, after its inflated objects
  const char* reason = nullptr;
  std::uint64_t err_offset = 0;
  std::int64_t err_inner = -1;
  bool end_reported = false;
  std::uint64_t n_containers = 0, n_objects = 0;

  BlfStatus error(const char* why, std::uint64_t offset, std::int64_t inner_offset) {
    reason = why;
    err_offset = offset;
    err_inner = inner_offset;
    return BlfStatus::kError;
  }
  BlfStatus outer_error(const char* why) { return error(why, object_offset, -1); }
  BlfStatus inner_error(const char* why) {
    return error(why, obj_container, inner_top_level ? -1 : obj_inner);
  }

  std::size_t in_avail() const { return in_len - in_pos; }
  void take(std::size_t n) {
    in_pos += n;
    file_pos += n;
  }
  // Copies input into head until it holds `want` bytes; true when it does.
  bool collect_head(std::size_t want) {
    const std::size_t n = std::min(want - head_have, in_avail());
    if (n == 0) return head_have == want;  // `in` may be null before the first feed()
    std::memcpy(head + head_have, in + in_pos, n);
    head_have += n;
    take(n);
    return head_have == want;
  }

  // Copies inflated bytes into obj until it holds `want`; true when it does.
  bool collect_obj(std::size_t want) {
    const std::size_t n = std::min(want - obj_have, inner_len - inner_pos);
    std::memcpy(obj + obj_have, inner + inner_pos, n);
    obj_have += n;
    inner_pos += n;
    return obj_have == want;
  }

  BlfStatus step_outer(bool& progressed);
  BlfStatus step_inner(BlfRecord& r, bool& produced);
  BlfStatus at_end();
};

BlfReader::BlfReader() : s_(std::make_unique<State>()) {
  s_->z_ready = inflateInit(&s_->z) == Z_OK;
}

BlfReader::~BlfReader() {
  if (s_->z_ready) inflateEnd(&s_->z);
}

void BlfReader::feed(const std::uint8_t* data, std::size_t size) {
  s_->in = data;
  s_->in_len = size;
  s_->in_pos = 0;
}

void BlfReader::finish() {
  s_->finished = true;
}

const BlfSystemTime& BlfReader::start_time() const {
  return s_->start;
}
const char* BlfReader::error_reason() const {
  return s_->reason;
}
std::uint64_t BlfReader::error_offset() const {
  return s_->err_offset;
}
std::int64_t BlfReader::error_inner_offset() const {
  return s_->err_inner;
}
std::uint64_t BlfReader::containers() const {
  return s_->n_containers;
}
std::uint64_t BlfReader::objects() const {
  return s_->n_objects;
}

BlfStatus BlfReader::next(BlfRecord& r) {
  State& s = *s_;
  for (;;) {
    // Objects first: the bytes already inflated.
    if (s.inner_pos < s.inner_len) {
      bool produced = false;
      const BlfStatus st = s.step_inner(r, produced);
      if (produced) return st;
      continue;
    }
    s.inner_pos = s.inner_len = 0;
    if (s.pending) {
      const char* why = s.pending;
      s.pending = nullptr;
      return s.outer_error(why);
    }
    if (s.outer == State::Outer::kDone) return BlfStatus::kEnd;
    bool progressed = false;
    const BlfStatus st = s.step_outer(progressed);
    if (st == BlfStatus::kError) return st;
    if (progressed) continue;
    if (!s.finished) return BlfStatus::kNeedInput;
    return s.at_end();
  }
}

BlfStatus BlfReader::State::at_end() {
  const Outer was = outer;
  outer = Outer::kDone;
  if (end_reported) return BlfStatus::kEnd;
  end_reported = true;
  switch (was) {
    case Outer::kFileHeader:
      return error("the file ends inside the file header (144 bytes)", 0, -1);
    case Outer::kObjectHeader:
      if (head_have > 0 && !outer_resync)
        return error("the file ends inside an object header", object_offset, -1);
      break;
    case Outer::kSkip:
      if (left > padding) return error("the file ends inside this object", object_offset, -1);
      break;
    case Outer::kContainerInfo:
    case Outer::kInflate:
    case Outer::kStored:
    case Outer::kRaw:
      return error("the file ends inside this object", object_offset, -1);
    case Outer::kDone:
      break;
  }
  if ((istate == Inner::kHeader && obj_have > 0 && !inner_resync) || istate == Inner::kBody ||
      (istate == Inner::kSkip && iskip > 0))
    return inner_error("the last container ends inside this object");
  return BlfStatus::kEnd;
}

BlfStatus BlfReader::State::step_outer(bool& progressed) {
  const std::size_t before = in_pos;
  switch (outer) {
    case Outer::kFileHeader: {
      if (!collect_head(blf::kFileHeaderSize)) break;
      head_have = 0;
      progressed = true;
      if (std::memcmp(head, "LOGG", 4) != 0) {
        outer = Outer::kDone;
        end_reported = true;
        return error("expected the signature 'LOGG' of a BLF file", 0, -1);
      }
      const std::uint32_t size = u32(head + 4);
      const std::uint8_t* t = head + 40;  // after the versions, sizes and object counts
      start = BlfSystemTime{u16(t),     u16(t + 2),  u16(t + 4),  u16(t + 6),
                            u16(t + 8), u16(t + 10), u16(t + 12), u16(t + 14)};
      outer = Outer::kSkip;
      after_skip = Outer::kObjectHeader;
      padding = 0;
      left = size > blf::kFileHeaderSize ? size - blf::kFileHeaderSize : 0;
      if (size < blf::kFileHeaderSize)
        return error("file header size below 144 bytes; read as 144", 0, -1);
      break;
    }
    case Outer::kObjectHeader: {
      if (head_have == 0) object_offset = file_pos;
      if (!head_signed) {
        if (head_have < 4 && !collect_head(4)) break;
        progressed = true;
        if (std::memcmp(head, kSignature, 4) != 0) {
          // Searched on a byte at a time; the first bad byte is reported, once.
          const bool first = !outer_resync;
          const std::uint64_t at = object_offset;
          outer_resync = true;
          std::memmove(head, head + 1, head_have - 1);
          --head_have;
          ++object_offset;
          if (first) return error("expected an object signature 'LOBJ'", at, -1);
          break;
        }
        head_signed = true;
        outer_resync = false;
      }
      if (!collect_head(kBaseHeader)) break;
      progressed = true;
      head_have = 0;
      head_signed = false;
      header_size = u16(head + 4);
      object_size = u32(head + 8);
      const std::uint32_t type = u32(head + 12);
      padding = object_size % 4;
      if (header_size < kBaseHeader || object_size < header_size) {
        // The search goes on after this signature.
        std::memmove(head, head + 4, kBaseHeader - 4);
        head_have = kBaseHeader - 4;
        outer_resync = true;
        object_offset += 4;
        return error("object size smaller than its header", object_offset - 4, -1);
      }
      if (type == blf::kLogContainer) {
        outer = Outer::kSkip;
        after_skip = Outer::kContainerInfo;
        left = header_size - kBaseHeader;
        if (object_size < header_size + kContainerInfo) {
          after_skip = Outer::kObjectHeader;
          left = object_size - kBaseHeader + padding;
          return outer_error("log container smaller than its header");
        }
        ++n_containers;
        break;
      }
      // An object outside a container: its bytes go to the object reader as they are.
      std::memcpy(inner, head, kBaseHeader);
      inner_len = kBaseHeader;
      inner_pos = 0;
      inner_base = 0;
      inflated = kBaseHeader;
      inner_container = object_offset;
      inner_top_level = true;
      outer = Outer::kRaw;
      left = object_size - kBaseHeader;
      break;
    }
    case Outer::kContainerInfo: {
      if (!collect_head(kContainerInfo)) break;
      head_have = 0;
      progressed = true;
      const std::uint16_t method = u16(head);
      expected_inflated = u32(head + 8);
      left = object_size - header_size - kContainerInfo;
      inflated = 0;
      stream_end = false;
      inner_container = object_offset;
      inner_top_level = false;
      if (method == 2 && z_ready && inflateReset(&z) == Z_OK) {
        outer = Outer::kInflate;
      } else if (method == 0) {
        outer = Outer::kStored;
      } else {
        outer = Outer::kSkip;
        after_skip = Outer::kObjectHeader;
        left += padding;
        return outer_error(method == 2 ? "zlib could not be set up"
                                       : "unknown compression method (0 none, 2 zlib)");
      }
      break;
    }
    case Outer::kInflate: {
      if (stream_end) {
        progressed = true;
        outer = Outer::kSkip;
        after_skip = Outer::kObjectHeader;
        if (left > 0) {
          left += padding;
          return outer_error("bytes after the end of the container's zlib data");
        }
        left = padding;
        if (inflated != expected_inflated)
          return outer_error("the container inflates to another size than its header says");
        break;
      }
      const std::size_t n = static_cast<std::size_t>(
          std::min<std::uint64_t>({left, in_avail(), std::numeric_limits<uInt>::max()}));
      z.next_in = const_cast<Bytef*>(in + in_pos);
      z.avail_in = static_cast<uInt>(n);
      z.next_out = inner;
      z.avail_out = kInnerBuffer;
      const int rc = ::inflate(&z, Z_NO_FLUSH);
      const std::size_t used = n - z.avail_in;
      const std::size_t out = kInnerBuffer - z.avail_out;
      take(used);
      left -= used;
      inner_base = inflated;
      inner_len = out;
      inner_pos = 0;
      inflated += out;
      if (rc == Z_STREAM_END) {
        stream_end = true;
        progressed = true;
      } else if (rc != Z_OK && rc != Z_BUF_ERROR) {
        progressed = true;
        outer = Outer::kSkip;
        after_skip = Outer::kObjectHeader;
        left += padding;
        // Reported after the objects inflated before the corruption, however the file's
        // bytes were handed over.
        pending = "the container's zlib data is corrupt";
        break;
      }
      if (used > 0 || out > 0) progressed = true;
      if (!progressed && left == 0) {
        progressed = true;
        outer = Outer::kSkip;
        after_skip = Outer::kObjectHeader;
        left = padding;
        return outer_error("the container's zlib data ends early");
      }
      break;
    }
    case Outer::kStored:
    case Outer::kRaw: {
      if (left == 0) {
        outer = Outer::kSkip;
        after_skip = Outer::kObjectHeader;
        left = padding;
        progressed = true;
        break;
      }
      const std::size_t n = static_cast<std::size_t>(
          std::min<std::uint64_t>({left, in_avail(), std::uint64_t{kInnerBuffer}}));
      if (n == 0) break;
      std::memcpy(inner, in + in_pos, n);
      take(n);
      left -= n;
      inner_base = inflated;
      inflated += n;
      inner_len = n;
      inner_pos = 0;
      break;
    }
    case Outer::kSkip: {
      const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(left, in_avail()));
      take(n);
      left -= n;
      if (left == 0) {
        outer = after_skip;
        after_skip = Outer::kObjectHeader;
        progressed = true;
      }
      break;
    }
    case Outer::kDone:
      break;
  }
  if (in_pos != before) progressed = true;
  return BlfStatus::kNeedInput;
}

BlfStatus BlfReader::State::step_inner(BlfRecord& r, bool& produced) {
  switch (istate) {
    case Inner::kHeader: {
      if (obj_have == 0) {
        obj_container = inner_container;
        obj_inner = static_cast<std::int64_t>(inner_base + inner_pos);
      }
      if (!obj_signed) {
        if (obj_have < 4 && !collect_obj(4)) return BlfStatus::kNeedInput;
        if (std::memcmp(obj, kSignature, 4) != 0) {
          const bool first = !inner_resync;
          inner_resync = true;
          if (first) {
            produced = true;
            inner_error("expected an object signature 'LOBJ'");
          }
          std::memmove(obj, obj + 1, obj_have - 1);
          --obj_have;
          ++obj_inner;
          return BlfStatus::kError;
        }
        obj_signed = true;
        inner_resync = false;
      }
      if (!collect_obj(kBaseHeader)) return BlfStatus::kNeedInput;
      obj_signed = false;
      const std::uint16_t hsize = u16(obj + 4);
      const std::uint32_t size = u32(obj + 8);
      const std::uint32_t type = u32(obj + 12);
      if (hsize < kBaseHeader || size < hsize) {
        produced = true;
        inner_error("object size smaller than its header");
        std::memmove(obj, obj + 4, kBaseHeader - 4);
        obj_have = kBaseHeader - 4;
        obj_inner += 4;
        inner_resync = true;
        return BlfStatus::kError;
      }
      ++n_objects;
      r.object_type = type;
      if (type == blf::kLogContainer || !decodes(type)) {
        obj_have = 0;
        istate = Inner::kSkip;
        iskip = size - kBaseHeader + size % 4;
        produced = true;
        if (type == blf::kLogContainer)
          return inner_error("a log container inside a log container");
        return BlfStatus::kSkipped;
      }
      obj_want = std::min<std::size_t>(size, kMaxObject);
      istate = Inner::kBody;
      return BlfStatus::kNeedInput;
    }
    case Inner::kBody: {
      if (!collect_obj(obj_want)) return BlfStatus::kNeedInput;
      const std::uint16_t hsize = u16(obj + 4);
      const std::uint16_t version = u16(obj + 6);
      const std::uint32_t size = u32(obj + 8);
      const std::uint32_t type = u32(obj + 12);
      obj_have = 0;
      istate = Inner::kSkip;
      iskip = size - obj_want + size % 4;
      produced = true;
      r.object_type = type;
      const std::size_t need = version == 1 ? 32 : 40;
      if (version != 1 && version != 2) return inner_error("unknown object header version");
      if (hsize < need) return inner_error("object header shorter than its version's");
      if (obj_want < hsize + min_body(type)) return inner_error("object too short for its type");
      const std::uint32_t flags = u32(obj + 16);
      const std::uint64_t t = u64(obj + 24);
      std::uint64_t scale = 0;
      if (flags == 1)
        scale = 10'000;
      else if (flags == 2)
        scale = 1;
      else
        return inner_error("unknown time unit flags (1: 10 us, 2: 1 ns)");
      if (t > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()) / scale)
        return inner_error("object time beyond 292 years");
      r.time_ns = static_cast<std::int64_t>(t * scale);
      if (const char* why = decode_body(type, obj + hsize, obj_want - hsize, r))
        return inner_error(why);
      return BlfStatus::kFrame;
    }
    case Inner::kSkip: {
      const std::size_t n =
          static_cast<std::size_t>(std::min<std::uint64_t>(iskip, inner_len - inner_pos));
      inner_pos += n;
      iskip -= n;
      if (iskip == 0) istate = Inner::kHeader;
      return BlfStatus::kNeedInput;
    }
  }
  return BlfStatus::kNeedInput;
}

}  // namespace tcestd::can
