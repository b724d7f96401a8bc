// tests/experiments/program_test.h — the fixture of the end-to-end tests that run the im3hrl
// program: a fresh temporary folder per test and Run(args), which captures the exit code and
// both output streams.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace im3hrl {

struct ProgramResult {
  int exit_code;
  std::string out;     // stdout
  std::string err;     // stderr
  std::string output;  // stdout then stderr
};

class ProgramTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/im3hrl_test_XXXXXX";
    dir_ = mkdtemp(pattern);
  }
  void TearDown() override { std::system(("rm -rf " + dir_).c_str()); }

  ProgramResult Run(const std::string& args) const {
    const std::string out = dir_ + "/stdout.txt", err = dir_ + "/stderr.txt";
    const std::string command =
        std::string(IM3HRL_BINARY) + " " + args + " > " + out + " 2> " + err;
    const int status = std::system(command.c_str());
    ProgramResult result{WIFEXITED(status) ? WEXITSTATUS(status) : -1, Read(out), Read(err), ""};
    result.output = result.out + result.err;
    return result;
  }

  static std::string Read(const std::string& path) {
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }

  std::string dir_;
};

}  // namespace im3hrl
