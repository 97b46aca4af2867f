#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <string>

#include "TestSupport.h"

namespace peduncle::test {

struct CliRun {
  int code = -1;
  std::string out, err;
};

inline std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s)
    q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// Runs the real `peduncle` binary with `args` (a shell fragment), capturing both streams.
inline CliRun runCli(const std::string& args) {
  TempDir dir;
  const std::string outFile = dir.file("stdout"), errFile = dir.file("stderr");
  const std::string cmd = quote(PEDUNCLE_CLI) + " " + args + " >" + quote(outFile) + " 2>" +
                          quote(errFile) + " </dev/null";
  const int status = std::system(cmd.c_str());
  CliRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = readBytes(outFile);
  r.err = readBytes(errFile);
  return r;
}

}  // namespace peduncle::test
