#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "tcestd/daemon/learned_state_status.hpp"
#include "tcestd/estimators/pipeline.hpp"

namespace tcestd::daemon {

// The learned-state file: what the estimators have learned (touchpoint, the friction table,
// counters) kept across restarts and crashes (docs/friction.md, "Learned state").
// Layout (little-endian; 48-byte header, then the payload):
//   0  magic "TCESTDLS"        8  u32 schema version     12 u32 payload length
//   16 u64 sequence            24 u64 vehicle identity   32 u64 node-axis identity
//   40 u32 CRC-32              44 u32 reserved, zero
// The CRC-32 (IEEE) of schemas 4 and 5 covers every byte of the file, its own four taken as
// zero, so any single flipped bit fails it. Schemas 1-3 (still read) leave bytes 40-47
// outside theirs (bytes 0..39 and the payload): their reserved word must read zero, so every
// bit of those files is checked too.
// Saved and loaded by learned_state_file.hpp.

/// Schema 2 adds the fused torque's m of (F.2) after the engagement count; schema 1 files
/// (without it) still load, the fusion starting from its prior. Schema 3 adds the
/// backstepping block; schema 4 has schema 3's payload under a CRC over the whole file.
/// Schema 5 is schema 4 with the provenance block at the end of the payload: which parts the
/// file holds (a part cleared by `tcestd state reset` starts from the configuration) and
/// what wrote it.
inline constexpr std::uint32_t kLearnedStateVersion = 5;
inline constexpr std::uint32_t kLearnedStateOldestVersion = 1;
inline constexpr std::size_t kLearnedStateHeaderSize = 48;
/// Schema 3's backstepping block: u8 present, 14 f64, u32 samples, u8 valid.
inline constexpr std::size_t kBacksteppingBlockSize = 1 + 14 * 8 + 4 + 1;
/// Schema 5's provenance block: u8 parts, u8 writer, i64 learned-until time, the
/// configuration's SHA-256 (32 bytes), the tcestd version (16 bytes, NUL-padded ASCII).
inline constexpr std::size_t kProvenanceBlockSize = 1 + 1 + 8 + 32 + 16;
/// The largest file: 64 nodes. The live daemon's buffer has this size.
inline constexpr std::size_t kLearnedStateMaxSize = kLearnedStateHeaderSize + 37 + 4 +
                                                    est::kMaxTableNodes * 36 + 32 +
                                                    kBacksteppingBlockSize + kProvenanceBlockSize;

/// The parts of a learned state, as `tcestd state reset --part` names them (schema 5's parts
/// byte): the touchpoint (the adaptive scheme's and the backstepping scheme's state, Ch. 2-3),
/// the friction table with its engagement count (Ch. 6), the fused torque's m of (F.2).
namespace learned_part {
inline constexpr std::uint8_t kTouchpoint = 1;
inline constexpr std::uint8_t kTable = 2;
inline constexpr std::uint8_t kTorque = 4;
inline constexpr std::uint8_t kAll = kTouchpoint | kTable | kTorque;
}  // namespace learned_part
/// The parts `s` holds: the touchpoint and table flags, the torque when m is not NaN.
std::uint8_t learned_parts(const est::PipelineLearnedState& s);
/// Clears the parts in `mask` to the form a file holds for an absent part (the structs'
/// defaults, the table's node axis kept, m NaN); the estimators start them from the
/// configuration.
void clear_learned_parts(est::PipelineLearnedState& s, std::uint8_t mask);

/// Which command wrote a file (schema 5).
enum class StateWriter : std::uint8_t {
  kUnknown = 0,  ///< schemas 1-4 do not say
  kRun = 1,      ///< `tcestd run`
  kReplay = 2,   ///< `tcestd replay --state`
  kReset = 3,    ///< `tcestd state reset --part`
};
const char* state_writer_name(StateWriter w);

/// What wrote a file (schema 5; all zero in older files).
struct LearnedStateProvenance {
  StateWriter writer = StateWriter::kUnknown;
  /// (ns since 1970, UTC) the time of the newest data the state learned from: the wall clock
  /// at the save for `run`, the log's time of the last frame for `replay`, kept by `reset`.
  std::int64_t learned_until_unix_ns = 0;
  /// SHA-256 of the configuration's files (config_sha256(), provenance.hpp); zero: unknown.
  std::array<std::uint8_t, 32> config_sha256{};
  /// The writing tcestd's version, NUL-padded.
  std::array<char, 16> tcestd_version{};
};
/// `version` copied into a provenance's field (cut at 15 characters).
void set_provenance_version(LearnedStateProvenance& p, const char* version);

/// Whose state it is: the vehicle (by name) and the table's node axis.
struct LearnedStateIdentity {
  std::uint64_t vehicle = 0;
  std::uint64_t axis = 0;
};
LearnedStateIdentity learned_state_identity(const std::string& vehicle_name,
                                            const est::AdaptiveTableParams& table);

/// CRC-32 (IEEE 802.3, reflected 0xEDB88320), table-driven; `crc` chains calls.
std::uint32_t crc32(const void* data, std::size_t n, std::uint32_t crc = 0);
/// The CRC a file of `version` carries at bytes 40-43 (`n` >= the header's 48 bytes):
/// schema 4 over all `n` bytes with bytes 40-43 as zero, schemas 1-3 over bytes 0..39 and
/// the payload.
std::uint32_t learned_state_crc(const std::uint8_t* file, std::size_t n, std::uint32_t version);

/// Everything a file holds, header and payload.
struct LearnedStateFile {
  std::uint32_t version = kLearnedStateVersion;
  std::uint64_t sequence = 0;
  LearnedStateIdentity id;
  LearnedStateProvenance provenance;  ///< schema 5
  est::PipelineLearnedState state;
};
/// Encodes `f` in its schema `f.version` (1..5) into `out` (allocates nothing); returns the
/// size, 0 when it does not fit or when a schema before 5 is asked to carry an absent part.
/// An absent part is written in its cleared form (clear_learned_parts), NaN as the quiet NaN.
std::size_t encode_learned_state_file(const LearnedStateFile& f, std::uint8_t* out,
                                      std::size_t capacity);
std::vector<std::uint8_t> encode_learned_state_file(const LearnedStateFile& f);

/// The current schema with the provenance `prov`.
std::vector<std::uint8_t> encode_learned_state(const est::PipelineLearnedState& s,
                                               const LearnedStateIdentity& id,
                                               std::uint64_t sequence,
                                               const LearnedStateProvenance& prov = {});
/// The same into `out` (allocates nothing); returns the size, 0 when it does not fit.
std::size_t encode_learned_state(const est::PipelineLearnedState& s, const LearnedStateIdentity& id,
                                 std::uint64_t sequence, std::uint8_t* out, std::size_t capacity,
                                 const LearnedStateProvenance& prov = {});

struct DecodedLearnedState {
  bool ok = false;
  std::string why;  ///< the first failed check
  est::PipelineLearnedState state;
  std::uint64_t sequence = 0;
  LearnedStateFile file;  ///< the whole file (its state and sequence as above)
};
/// A file checked against its own header (magic, schema, length, CRC, layout; in schema 5
/// also that the parts byte names known parts, an absent part is in its cleared form and a
/// flag byte is 0 or 1), whoever's vehicle and axis it is.
DecodedLearnedState decode_learned_state_file(const std::uint8_t* data, std::size_t n);
/// The same, and written for the vehicle and node axis `id`.
DecodedLearnedState decode_learned_state(const std::uint8_t* data, std::size_t n,
                                         const LearnedStateIdentity& id);

}  // namespace tcestd::daemon
