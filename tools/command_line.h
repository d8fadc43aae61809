// The command line of the tools and benchmarks: --help or -h anywhere prints the usage to
// stdout and exits 0 (before any other argument is judged); an unknown option or a missing
// value prints the usage to stderr and exits 2.
#pragma once

#include <cstring>
#include <stdexcept>
#include <string>

namespace iwander_cbmpc {
namespace tools {

inline bool helpRequested(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) return true;
  }
  return false;
}

// A command line the tool cannot run; what() says why.
struct UsageError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// The value of the option at argv[i]; i moves on to it. Throws UsageError when there is none.
inline const char* optionValue(int argc, char** argv, int& i) {
  if (i + 1 >= argc) throw UsageError(std::string("missing value after ") + argv[i]);
  return argv[++i];
}

}  // namespace tools
}  // namespace iwander_cbmpc
