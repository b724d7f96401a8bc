// tests/algorithms/temp_h5_file.h — a fresh HDF5 file in the temp directory for Save/Load
// round-trip tests, removed at the end of the test; Reopen() makes loads really read from disk.
#pragma once

#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "engine/results/hdf5_util.h"

namespace im3hrl {

// A fresh HDF5 file in the temp directory, removed at the end of the test.
class TempFile {
 public:
  TempFile() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = (std::filesystem::temp_directory_path() /
             ("im3hrl_" + std::string(info->name()) + "_" + std::to_string(::getpid()) + ".h5"))
                .string();
    file_ = engine::h5::Hid(H5Fcreate(path_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT),
                            H5Fclose);
    engine::h5::Check(file_.get(), "create " + path_);
  }
  ~TempFile() {
    file_.Reset();
    std::filesystem::remove(path_);
  }
  hid_t get() const { return file_.get(); }
  // Closes and reopens read-only, so loads really read from disk.
  void Reopen() {
    file_.Reset();
    file_ = engine::h5::Hid(H5Fopen(path_.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    engine::h5::Check(file_.get(), "open " + path_);
  }

 private:
  std::string path_;
  engine::h5::Hid file_;
};

}  // namespace im3hrl
