#pragma once
// Scratch folders and files for tests that run crawlsim on scripts they write.
#include <filesystem>
#include <fstream>
#include <string>

#include "Process.h"

namespace crawlsim::test {

// An empty folder <tmp>/crawlsim_<prefix>_<name>, made afresh.
inline std::filesystem::path makeScratch(const std::string& prefix, const std::string& name) {
  std::filesystem::path d = std::filesystem::temp_directory_path() / ("crawlsim_" + prefix + "_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline std::filesystem::path writeIn(const std::filesystem::path& dir, const std::string& file, const std::string& text) {
  std::ofstream(dir / file) << text;
  return dir / file;
}

inline bool has(const CommandResult& r, const std::string& s) { return r.output.find(s) != std::string::npos; }

}  // namespace crawlsim::test
