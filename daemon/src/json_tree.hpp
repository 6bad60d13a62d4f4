// The JSON document tree the learned-state reader works on (state_json_reader.cpp): every
// value with the place it starts at, so that an unknown key, a wrong type or a value out of
// range is reported at its own `file:line:col`.
#pragma once

#include <string>
#include <vector>

namespace tcestd::daemon::json {

struct JValue;
struct JMember;

struct JValue {
  enum Kind { kNull, kBool, kNumber, kString, kArray, kObject } kind = kNull;
  int line = 0, col = 0;
  bool boolean = false;
  std::string text;  ///< a number's token, a string's decoded bytes
  std::vector<JValue> items;
  std::vector<JMember> members;
};

struct JMember {
  std::string key;
  int line = 0, col = 0;
  JValue value;
};

// A failure: the first one stops the read.
struct JsonError {
  int line = 0, col = 0;
  std::string what;
};

/// "null", "a boolean", "a number"... for messages.
const char* kind_name(JValue::Kind k);

/// Parses `text` as one RFC 8259 document into `v`; false with `e` at the first failure.
bool parse_document(const std::string& text, JValue& v, JsonError& e);

}  // namespace tcestd::daemon::json
