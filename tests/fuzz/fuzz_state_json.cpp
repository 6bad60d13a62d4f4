// libFuzzer: the JSON reader of `tcestd state import` on any bytes. It must never crash, and
// every refusal names its place; a document it accepts encodes into a file that decodes,
// whose export it accepts again and encodes into the same bytes (export then import is the
// identity on files, docs/files.md "Learned state commands").
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "tcestd/daemon/learned_state.hpp"
#include "tcestd/daemon/state_json.hpp"

using namespace tcestd;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  daemon::LearnedStateFile f;
  std::string error;
  if (!daemon::learned_state_from_json(text, "in.json", f, error)) {
    if (error.rfind("in.json:", 0) != 0) std::abort();  // file:line:col first
    return 0;
  }
  const std::vector<std::uint8_t> bytes = daemon::encode_learned_state_file(f);
  if (bytes.empty()) std::abort();
  const daemon::DecodedLearnedState d =
      daemon::decode_learned_state_file(bytes.data(), bytes.size());
  if (!d.ok) std::abort();
  std::string doc, why;
  if (!daemon::learned_state_to_json(d.file, doc, why)) std::abort();
  daemon::LearnedStateFile g;
  if (!daemon::learned_state_from_json(doc, "export", g, error)) std::abort();
  if (daemon::encode_learned_state_file(g) != bytes) std::abort();
  return 0;
}
