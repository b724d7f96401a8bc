// engine/core/state_archive.h — one listing of an object's state for both checkpoint directions.
// A stateful class names each field once, in one function used to save and to load:
//   void Archive(engine::StateArchive& a) {
//     a.Value("steps", steps_);       // a scalar (an attribute)
//     a.Array("m", m_);               // an array of the size the object has (a dataset)
//     a.Child("actor", actor_);       // a member with an Archive of its own (a group)
//     a.Expect("window", window, "saved selector has another window");  // a shape check
//   }
// The writer stores each field; the reader restores it, refusing (engine::InputError naming
// the field's path) a missing field, another type or another size. The engine supplies both
// (engine/results/hdf5_archive.h); nothing here knows the file format. Saving goes through the
// same non-const function: a writer only reads the fields it is given.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "engine/core/check.h"

namespace im3hrl::engine {

// The files behind an object's large blocks when the archive keeps them outside the checkpoint
// (a trial checkpoint does: each block in a file of its own, written again only when it
// changed). Owned by the object, kept up to date by the archive; not part of the state.
struct BlockFiles {
  std::vector<std::string> file;      // per block: the file holding its last saved floats, or ""
  std::vector<char> changed;          // per block: changed since that save
  std::vector<uint64_t> digest;       // per block: Digest64 of its floats as last saved or loaded
  std::vector<std::string> replaced;  // files the last save replaced (removed at the next one)
  bool swept = false;                 // whether the folder was cleared of files of no checkpoint
  int64_t generation = 0;             // saves so far (file names carry it)
  int64_t written = 0;                // block files written (for tests and benchmarks)
  void Resize(size_t blocks) {
    file.resize(blocks);
    changed.resize(blocks, 1);
    digest.resize(blocks, 0);
  }
};

class StateArchive {
 public:
  virtual ~StateArchive() = default;
  virtual bool loading() const = 0;
  // Where this archive is in the checkpoint ("/agent/ddpg/actor"), for messages.
  virtual std::string path() const = 0;

  // Scalars. Integers are stored as int64, bools as 0/1.
  virtual void Value(const std::string& name, int64_t& value) = 0;
  virtual void Value(const std::string& name, double& value) = 0;
  virtual void Value(const std::string& name, std::string& value) = 0;
  void Value(const std::string& name, int& value);
  void Value(const std::string& name, bool& value);
  // Whether a scalar `name` is there to load (a writer: true). For fields that older
  // checkpoints lack: they keep their value.
  virtual bool Has(const std::string& name) = 0;

  // Arrays of the size the object already has (loading refuses another size).
  virtual void Array(const std::string& name, float* data, size_t n) = 0;
  virtual void Array(const std::string& name, double* data, size_t n) = 0;
  void Array(const std::string& name, Eigen::VectorXf& v) {
    Array(name, v.data(), static_cast<size_t>(v.size()));
  }
  void Array(const std::string& name, Eigen::VectorXd& v) {
    Array(name, v.data(), static_cast<size_t>(v.size()));
  }
  // Arrays whose length is state (loading resizes). Integers are stored as int32; `expected`
  // >= 0: loading refuses another length.
  virtual void List(const std::string& name, std::vector<float>& values) = 0;
  virtual void List(const std::string& name, std::vector<double>& values) = 0;
  virtual void List(const std::string& name, std::vector<int>& values, int64_t expected = -1) = 0;
  void List(const std::string& name, Eigen::VectorXf& v);
  void List(const std::string& name, std::vector<int64_t>& values);  // stored as doubles

  // A member object with `void Archive(StateArchive&)`, in a child of this archive.
  template <typename T>
  void Child(const std::string& name, T& object) {
    std::unique_ptr<StateArchive> child = OpenChild(name);
    object.Archive(*child);
  }
  virtual std::unique_ptr<StateArchive> OpenChild(const std::string& name) = 0;

  // A value fixed by the object's construction (a shape, a config field): written on save;
  // loading refuses another value with InputError(`what`).
  template <typename T>
  void Expect(const std::string& name, T value, const std::string& what) {
    T saved = value;
    Value(name, saved);
    if (loading() && saved != value) throw InputError(what);
  }
  void Expect(const std::string& name, const std::vector<int>& values, const std::string& what);

  // Large float blocks (an episode store's), `sizes[b]` floats at `data[b]`, stored as
  // "<name>_<b>": inline, or (when the checkpoint keeps blocks apart) each in a file of its own,
  // written only when `files.changed[b]`. Loading fills the blocks and `files`.
  virtual void Blocks(const std::string& name, const std::vector<float*>& data,
                      const std::vector<size_t>& sizes, BlockFiles& files) = 0;
};

}  // namespace im3hrl::engine
