// tests/algorithms/temp_h5_file.h — a fresh HDF5 file in the temp directory for checkpoint
// round-trip tests, removed at the end of the test; Reopen() makes loads really read from disk.
// SaveTo/LoadFrom run an object's one state listing (Archive, or an agent's ArchiveState)
// through the engine's HDF5 writer and reader, as a trial checkpoint does.
#pragma once

#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <type_traits>

#include "engine/core/agent.h"
#include "engine/results/hdf5_archive.h"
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

template <typename T>
void ArchiveWith(engine::StateArchive& archive, T& object) {
  if constexpr (std::is_base_of_v<engine::Agent, T>) {
    object.ArchiveState(archive);
  } else {
    object.Archive(archive);
  }
}

// Writes `object`'s state into `group`.
template <typename T>
void SaveTo(hid_t group, T& object) {
  engine::Hdf5Archive writer(group, engine::Hdf5Archive::Mode::kWrite);
  ArchiveWith(writer, object);
}

// Restores `object`'s state from `group`.
template <typename T>
void LoadFrom(hid_t group, T& object) {
  engine::Hdf5Archive reader(group, engine::Hdf5Archive::Mode::kRead);
  ArchiveWith(reader, object);
}

}  // namespace im3hrl
