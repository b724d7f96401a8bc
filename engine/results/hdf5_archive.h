// engine/results/hdf5_archive.h — the HDF5 writer and reader of engine::StateArchive: scalars
// as attributes, arrays as 1-D datasets, children as groups, blocks as datasets or (when the
// file's root names a folder in kExternalBlocksDirAttribute, as a trial checkpoint does) as
// external links to files of their own in that folder, one per block, written only when the
// block changed. The layout is the one checkpoints have always had, so older ones still load.
#pragma once

#include <hdf5.h>

#include <string>

#include "engine/core/state_archive.h"
#include "engine/results/hdf5_util.h"

namespace im3hrl::engine {

// Root attribute of a checkpoint file: the folder its episode-store blocks are kept in.
inline constexpr const char* kExternalBlocksDirAttribute = "external_blocks_dir";

class Hdf5Archive final : public StateArchive {
 public:
  enum class Mode { kWrite, kRead };
  // Writes into or reads from `group` (not owned).
  Hdf5Archive(hid_t group, Mode mode);

  bool loading() const override { return mode_ == Mode::kRead; }
  std::string path() const override;
  void Value(const std::string& name, int64_t& value) override;
  void Value(const std::string& name, double& value) override;
  void Value(const std::string& name, std::string& value) override;
  using StateArchive::Value;
  bool Has(const std::string& name) override;
  void Array(const std::string& name, float* data, size_t n) override;
  void Array(const std::string& name, double* data, size_t n) override;
  using StateArchive::Array;
  void List(const std::string& name, std::vector<float>& values) override;
  void List(const std::string& name, std::vector<double>& values) override;
  void List(const std::string& name, std::vector<int>& values, int64_t expected = -1) override;
  using StateArchive::List;
  std::unique_ptr<StateArchive> OpenChild(const std::string& name) override;
  void Blocks(const std::string& name, const std::vector<float*>& data,
              const std::vector<size_t>& sizes, BlockFiles& files) override;

 private:
  Hdf5Archive(h5::Hid owned, Mode mode);
  void SaveExternalBlocks(const std::string& name, const std::string& dir,
                          const std::vector<float*>& data, const std::vector<size_t>& sizes,
                          BlockFiles& files);
  std::string Where(const std::string& name) const;

  h5::Hid owned_;
  hid_t group_;
  Mode mode_;
};

}  // namespace im3hrl::engine
