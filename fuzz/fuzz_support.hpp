// What the harnesses share: a scratch folder per process for parsers that
// read files, and the one way a bad input may end: an agronav::Error (the
// typed errors of error.hpp). Anything else (another exception, a crash, a
// leak, undefined behaviour, a hang) escapes to libFuzzer, which reports it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "agronav/error.hpp"

namespace agronav::fuzz {

// Never destroyed: the exit handler that removes the folder runs after the
// static objects are gone.
inline const std::string& ScratchDir() {
  static const std::string* dir = [] {
    char pattern[] = "/tmp/agronav-fuzz-XXXXXX";
    const char* made = mkdtemp(pattern);
    if (!made) std::abort();
    auto* path = new std::string(made);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(*dir, ec);
    });
    return path;
  }();
  return *dir;
}

// `name` inside the scratch folder (folders created), holding the bytes.
inline std::string WriteScratch(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path path = std::filesystem::path(ScratchDir()) / name;
  std::filesystem::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data),
                                                                 static_cast<std::streamsize>(size));
  return path.string();
}

inline std::string Text(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

template <class Parse>
void ExpectOnlyAgronavErrors(Parse&& parse) {
  try {
    parse();
  } catch (const Error&) {
    // a clear message for a bad input: the contract
  }
}

}  // namespace agronav::fuzz
