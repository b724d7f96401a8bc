// tests/experiments/program_test.h — the fixture of the end-to-end tests that run the im3hrl
// program: a fresh temporary folder per test and Run(args), which captures the exit code and
// both output streams; TrialDatasets(file) for comparing result files dataset by dataset.
#pragma once

#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "engine/results/hdf5_util.h"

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

// Every dataset under /trials, as raw bytes, keyed by path.
inline std::map<std::string, std::string> TrialDatasets(const std::string& path) {
  std::map<std::string, std::string> datasets;
  hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(file, 0) << path;
  if (file < 0) return datasets;
  H5Ovisit(
      file, H5_INDEX_NAME, H5_ITER_INC,
      [](hid_t root, const char* name, const H5O_info_t* info, void* out) -> herr_t {
        if (info->type != H5O_TYPE_DATASET || std::string(name).rfind("trials/", 0) != 0) return 0;
        hid_t d = H5Dopen2(root, name, H5P_DEFAULT);
        hid_t type = H5Dget_type(d);
        hid_t space = H5Dget_space(d);
        std::string data;
        if (H5Tget_class(type) == H5T_STRING) {
          for (const std::string& s : engine::h5::ReadStrings(root, name)) data += s + '\n';
        } else {
          data.resize(static_cast<size_t>(H5Sget_simple_extent_npoints(space)) * H5Tget_size(type));
          if (!data.empty()) H5Dread(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data());
        }
        (*static_cast<std::map<std::string, std::string>*>(out))[name] = data;
        H5Sclose(space);
        H5Tclose(type);
        H5Dclose(d);
        return 0;
      },
      &datasets);
  H5Fclose(file);
  return datasets;
}

}  // namespace im3hrl
