// Helpers shared by the unit tests: fixture paths and a scratch directory;
// where a test binary knows the CLI's (AGRONAV_BINARY), running it.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "agronav/error.hpp"

namespace agronav::test {

inline std::string SharedData(const std::string& relative) { return std::string(AGRONAV_SHARED_DATA) + "/" + relative; }

inline std::string TestData(const std::string& relative) {
  return (std::filesystem::path(__FILE__).parent_path() / "data" / relative).string();
}

// A fresh directory per test, named after it.
inline std::string ScratchDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir =
      std::filesystem::path(AGRONAV_TEST_TMP) / (std::string(info->test_suite_name()) + "." + info->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

#ifdef AGRONAV_BINARY
struct CliOutcome {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

// The agronav binary with `args` (`environment`: VAR=value words before it),
// under a time limit, so that a hang fails the test instead of CI.
inline CliOutcome RunAgronav(const std::string& args, const std::string& environment = "") {
  const std::string command = environment + " timeout 300 " + std::string(AGRONAV_BINARY) + " " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  EXPECT_NE(pipe, nullptr);
  if (!pipe) return {};
  std::string output;
  std::array<char, 4096> buffer;
  while (size_t n = fread(buffer.data(), 1, buffer.size(), pipe)) output.append(buffer.data(), n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), output};
}
#endif

inline std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), {}};
}

// How often `what` occurs in `text` (overlaps counted).
inline int Occurrences(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// `load(path)` must throw an InputError that names the file and the problem.
template <class Load>
void ExpectInputError(Load&& load, const std::string& path, const std::string& problem) {
  try {
    load(path);
    ADD_FAILURE() << path << ": no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr(path));
    EXPECT_THAT(e.what(), ::testing::HasSubstr(problem));
  }
}

}  // namespace agronav::test
