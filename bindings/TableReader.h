#pragma once
// Reads fields of a Lua table with a dotted path for error messages, and rejects the
// fields nobody asked for (naming the nearest valid one).
#include <string>
#include <vector>

#include "LuaSandbox.h"

namespace crawlsim {

class TableReader {
 public:
  // Reads the table at stack index `idx`; `where` is "file" or "file: field" for messages.
  TableReader(lua_State* L, int idx, std::string where, std::string path = "");

  // Required: a missing one is reported by rejectUnknown(), after any unknown field (a
  // typo names the field typed, not the one it hides); until then it reads as NaN.
  double number(const char* key);
  double number(const char* key, double fallback);      // optional
  std::string string(const char* key, const std::string& fallback);
  bool has(const char* key);
  TableReader sub(const char* key);                     // required sub-table
  // Throws if the table holds keys not read so far, else if a required field was missing.
  // Every reader of a required field calls it.
  void rejectUnknown();

  std::string fieldPath(const char* key) const;
  [[noreturn]] void fail(const char* key, const std::string& what) const;
  // "is missing", or "unknown field 'x' (did you mean 'key'?)" if a near-miss key exists.
  [[noreturn]] void failMissing(const char* key) const;
  std::string nearMiss(const char* key) const;

 private:
  int pushField(const char* key);  // pushes t[key], returns its Lua type
  lua_State* L_;
  int idx_;
  std::string where_;
  std::string path_;
  std::vector<std::string> known_;
  std::string missing_;  // the first required field found missing
};

// Levenshtein distance, for "did you mean" hints.
std::size_t editDistance(const std::string& a, const std::string& b);
std::string nearestName(const std::string& name, const std::vector<std::string>& candidates);

}  // namespace crawlsim
