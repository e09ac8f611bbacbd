#pragma once
// Runs the `canopy` executable of this build (CANOPY_EXE, set by tests/CMakeLists.txt for the
// apps tests) with a command line, standard input closed, and captures what it prints.
#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace canopy::test {

struct CmdResult {
  int code = -1;
  std::string output;  ///< stdout and stderr
};

inline CmdResult run_canopy(const std::string& args) {
  const std::string cmd = std::string(CANOPY_EXE) + " " + args + " 2>&1 </dev/null";
  CmdResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) r.output += buf;
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace canopy::test
