#pragma once
// Checks of command-line values that say what is wrong: the option's name (CLI11 puts it
// in front: "--seed: ..."), its range, and the value given. They run on the text before
// CLI11 converts it, so "-1" never wraps to 2^64 - 1 and "abc" never reads as "not in range".
#include <CLI/CLI.hpp>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <string>

namespace crawlsim {

// A number in [lo, hi] (`unit` shown after the range, "" for none).
inline CLI::Validator numberIn(double lo, double hi, const std::string& unit = "") {
  const std::string range = fmt::format("[{}, {}]{}", lo, hi, unit.empty() ? "" : " " + unit);
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        const char* s = text.c_str();
        char* end = nullptr;
        errno = 0;
        const double v = std::strtod(s, &end);
        if (end == s || *end != '\0' || errno == ERANGE || !std::isfinite(v))
          return fmt::format("'{}' is not a number; give a number in {}", text, range);
        if (v < lo || v > hi) return fmt::format("{} is out of range; give a number in {}", text, range);
        return {};
      },
      "in " + range, "numberIn");
}

// A whole number in [lo, hi].
inline CLI::Validator integerIn(long long lo, long long hi) {
  const std::string range = fmt::format("[{}, {}]", lo, hi);
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        const char* s = text.c_str();
        char* end = nullptr;
        errno = 0;
        const long long v = std::strtoll(s, &end, 10);
        if (end == s || *end != '\0') return fmt::format("'{}' is not a whole number; give one in {}", text, range);
        if (errno == ERANGE || v < lo || v > hi)
          return fmt::format("{} is out of range; give a whole number in {}", text, range);
        return {};
      },
      "integer in " + range, "integerIn");
}

// "I/N": the I-th of N slices, 1 <= I <= N <= max_n.
inline CLI::Validator shardSpec(int max_n) {
  return CLI::Validator(
      [max_n](std::string& text) -> std::string {
        int i = 0, n = 0;
        char extra = 0;
        if (std::sscanf(text.c_str(), "%d/%d%c", &i, &n, &extra) != 2 || i < 1 || n < 1 || i > n || n > max_n)
          return fmt::format("must be I/N with whole numbers 1 <= I <= N <= {}, got '{}'", max_n, text);
        return {};
      },
      "I/N, 1 <= I <= N", "shardSpec");
}

// A Lua script that exists (not a folder, not some other file): scenario and sweep files.
inline CLI::Validator luaScript(const std::string& what) {
  return CLI::Validator(
      [what](std::string& path) -> std::string {
        namespace fs = std::filesystem;
        std::error_code ec;
        const auto st = fs::status(path, ec);
        if (!fs::exists(st)) return fmt::format("{}: no such {} file", path, what);
        if (fs::is_directory(st)) return fmt::format("{} is a folder, not a {} file (give its .lua file)", path, what);
        if (fs::path(path).extension() != ".lua")
          return fmt::format("{} is not a Lua script: a {} file ends in .lua", path, what);
        if (!fs::is_regular_file(st)) return fmt::format("{} is not a regular file", path);
        return {};
      },
      "FILE.lua", "luaScript");
}

}  // namespace crawlsim
