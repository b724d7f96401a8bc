#include "engine/results/hdf5_archive.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <set>
#include <stdexcept>

#include "engine/core/check.h"
#include "engine/results/content_digest.h"
#include "engine/results/result_writer.h"

namespace im3hrl::engine {
namespace {

// The folder of the file the group is in, as the file was opened ("." for a bare name).
std::string FolderOfFile(hid_t group) {
  char name[4096];
  const ssize_t length = H5Fget_name(group, name, sizeof(name));
  h5::Check(length, "the file name of a checkpoint group");
  return DirectoryOf(std::string(name, std::min<size_t>(length, sizeof(name) - 1)));
}

// A block file's name as a link stores it (relative to the checkpoint's folder, so a folder that
// moved still resumes) resolved to a path this process can open.
std::string Resolve(const std::string& folder, const std::string& stored) {
  return stored.empty() || stored.front() == '/' ? stored : folder + "/" + stored;
}

// The folder the group's file keeps external blocks in, relative to the file's folder ("" for
// none: the blocks go inline).
std::string ExternalBlocksDirOf(hid_t group) {
  h5::Hid file(H5Iget_file_id(group), H5Fclose);
  h5::Check(file.get(), "the file of a checkpoint group");
  h5::Hid root(H5Gopen2(file.get(), "/", H5P_DEFAULT), H5Gclose);
  h5::Check(root.get(), "the root group of a checkpoint");
  if (H5Aexists(root.get(), kExternalBlocksDirAttribute) <= 0) return "";
  return h5::ReadStringAttribute(root.get(), kExternalBlocksDirAttribute);
}

// Digests are stored as int64 attributes holding the 64 bits.
int64_t AsStored(uint64_t digest) {
  int64_t stored;
  std::memcpy(&stored, &digest, sizeof(stored));
  return stored;
}
uint64_t FromStored(int64_t stored) {
  uint64_t digest;
  std::memcpy(&digest, &stored, sizeof(digest));
  return digest;
}

// The group's path as a file-name prefix ("/agent/replay/store" → "agent.replay.store"), so
// that the block files of one checkpoint keep apart.
std::string FilePrefix(const std::string& path) {
  std::string prefix = path;
  while (!prefix.empty() && prefix.front() == '/') prefix.erase(prefix.begin());
  std::replace(prefix.begin(), prefix.end(), '/', '.');
  return prefix.empty() ? "store" : prefix;
}

// The file an external link `name` in `group` points to; "" if it is not an external link.
std::string ExternalLinkTarget(hid_t group, const std::string& name) {
  H5L_info_t info;
  if (H5Lget_info(group, name.c_str(), &info, H5P_DEFAULT) < 0 || info.type != H5L_TYPE_EXTERNAL) {
    return "";
  }
  std::vector<char> value(info.u.val_size);
  h5::Check(H5Lget_val(group, name.c_str(), value.data(), value.size(), H5P_DEFAULT),
            "the target of " + name);
  unsigned flags = 0;
  const char* file = nullptr;
  const char* object = nullptr;
  h5::Check(H5Lunpack_elink_val(value.data(), value.size(), &flags, &file, &object),
            "the target of " + name);
  return file != nullptr ? file : "";
}

// fsync of a file or folder; a failure throws naming it (a checkpoint must not link a block that
// may not be on disk).
void SyncToDisk(const std::string& path, int flags) {
  const int fd = open(path.c_str(), flags);
  if (fd < 0 || fsync(fd) != 0) {
    const std::string reason = std::strerror(errno);
    if (fd >= 0) close(fd);
    throw std::runtime_error("cannot sync " + path + " to disk: " + reason);
  }
  close(fd);
}

template <typename T>
void CopyExact(const std::vector<T>& from, T* to, size_t n, const std::string& where) {
  if (from.size() != n) {
    throw InputError("saved " + where + " has " + std::to_string(from.size()) +
                     " values, expected " + std::to_string(n));
  }
  std::copy(from.begin(), from.end(), to);
}

}  // namespace

Hdf5Archive::Hdf5Archive(hid_t group, Mode mode) : group_(group), mode_(mode) {}

Hdf5Archive::Hdf5Archive(h5::Hid owned, Mode mode)
    : owned_(std::move(owned)), group_(owned_.get()), mode_(mode) {}

std::string Hdf5Archive::path() const {
  char name[1024];
  const ssize_t length = H5Iget_name(group_, name, sizeof(name));
  h5::Check(length, "the name of a checkpoint group");
  return std::string(name, std::min<size_t>(static_cast<size_t>(length), sizeof(name) - 1));
}

std::string Hdf5Archive::Where(const std::string& name) const { return path() + "/" + name; }

void Hdf5Archive::Value(const std::string& name, int64_t& value) {
  if (loading()) {
    value = h5::ReadInt64Attribute(group_, name);
  } else {
    h5::WriteAttribute(group_, name, value);
  }
}

void Hdf5Archive::Value(const std::string& name, double& value) {
  if (loading()) {
    value = h5::ReadDoubleAttribute(group_, name);
  } else {
    h5::WriteAttribute(group_, name, value);
  }
}

void Hdf5Archive::Value(const std::string& name, std::string& value) {
  if (loading()) {
    value = h5::ReadStringAttribute(group_, name);
  } else {
    h5::WriteAttribute(group_, name, value);
  }
}

bool Hdf5Archive::Has(const std::string& name) {
  return !loading() || H5Aexists(group_, name.c_str()) > 0;
}

void Hdf5Archive::Array(const std::string& name, float* data, size_t n) {
  if (loading()) {
    CopyExact(h5::ReadFloats(group_, name), data, n, Where(name));
  } else {
    h5::WriteFloats(group_, name, data, n);
  }
}

void Hdf5Archive::Array(const std::string& name, double* data, size_t n) {
  if (loading()) {
    CopyExact(h5::ReadDoubles(group_, name), data, n, Where(name));
  } else {
    h5::WriteDoubles(group_, name, data, n);
  }
}

void Hdf5Archive::List(const std::string& name, std::vector<float>& values) {
  if (loading()) {
    values = h5::ReadFloats(group_, name);
  } else {
    h5::WriteFloats(group_, name, values.data(), values.size());
  }
}

void Hdf5Archive::List(const std::string& name, std::vector<double>& values) {
  if (loading()) {
    values = h5::ReadDoubles(group_, name);
  } else {
    h5::WriteDoubles(group_, name, values.data(), values.size());
  }
}

void Hdf5Archive::List(const std::string& name, std::vector<int>& values, int64_t expected) {
  if (loading()) {
    values = h5::ReadInts(group_, name, expected);
  } else {
    h5::WriteInts(group_, name, std::vector<int32_t>(values.begin(), values.end()));
  }
}

std::unique_ptr<StateArchive> Hdf5Archive::OpenChild(const std::string& name) {
  h5::Hid child = loading() ? h5::OpenGroup(group_, name) : h5::CreateGroup(group_, name);
  return std::unique_ptr<StateArchive>(new Hdf5Archive(std::move(child), mode_));
}

void Hdf5Archive::Blocks(const std::string& name, const std::vector<float*>& data,
                         const std::vector<size_t>& sizes, BlockFiles& files) {
  files.Resize(std::max(files.file.size(), data.size()));
  if (loading()) {
    files.file.assign(files.file.size(), "");
    files.replaced.clear();
    files.swept = false;
    const std::string folder = FolderOfFile(group_);
    for (size_t b = 0; b < data.size(); ++b) {
      const std::string block = name + "_" + std::to_string(b);
      const std::string stored = ExternalLinkTarget(group_, block);
      if (!stored.empty() && access(Resolve(folder, stored).c_str(), R_OK) != 0) {
        throw InputError("the episode block file " + Resolve(folder, stored) + " of " +
                         Where(block) + " cannot be read: " + std::strerror(errno));
      }
      CopyExact(h5::ReadFloats(group_, block), data[b], sizes[b], Where(block));
      // A block read from a file of its own is unchanged until the object changes it.
      files.file[b] = Resolve(folder, stored);
      files.changed[b] = files.file[b].empty() ? 1 : 0;
      const std::string digest = block + "_digest";
      files.digest[b] = H5Aexists(group_, digest.c_str()) > 0
                            ? FromStored(h5::ReadInt64Attribute(group_, digest))
                            : Digest64(data[b], sizes[b] * sizeof(float));
    }
    if (H5Aexists(group_, "save_generation") > 0) {
      files.generation = h5::ReadInt64Attribute(group_, "save_generation");
    }
    return;
  }
  const std::string dir = ExternalBlocksDirOf(group_);
  if (!dir.empty()) {
    SaveExternalBlocks(name, dir, data, sizes, files);
    return;
  }
  for (size_t b = 0; b < data.size(); ++b) {
    h5::WriteFloats(group_, name + "_" + std::to_string(b), data[b], sizes[b]);
  }
}

void Hdf5Archive::SaveExternalBlocks(const std::string& name, const std::string& dir,
                                     const std::vector<float*>& data,
                                     const std::vector<size_t>& sizes, BlockFiles& files) {
  namespace fs = std::filesystem;
  h5::WriteAttribute(group_, "save_generation", files.generation + 1);
  const std::string prefix = FilePrefix(path());
  const std::string folder = FolderOfFile(group_);
  const std::string dir_path = Resolve(folder, dir);  // where this process writes them
  std::error_code ignored;
  if (!files.swept) {
    // Files of this object that no saved checkpoint refers to: an interrupted save's, or an
    // earlier run's (a run without --resume starts its checkpoints afresh).
    std::set<std::string> kept(files.file.begin(), files.file.end());
    for (const fs::directory_entry& entry : fs::directory_iterator(dir_path, ignored)) {
      const std::string file = entry.path().filename().string();
      if (file.rfind(prefix + "." + name + "_", 0) == 0 && !kept.count(entry.path().string())) {
        fs::remove(entry.path(), ignored);
      }
    }
    files.swept = true;
  }
  // The checkpoint that used these files has been replaced whole by the last save's.
  for (const std::string& replaced : files.replaced) fs::remove(replaced, ignored);
  files.replaced.clear();
  ++files.generation;
  for (size_t b = 0; b < data.size(); ++b) {
    const std::string block = name + "_" + std::to_string(b);
    if (files.changed[b] || files.file[b].empty()) {
      const std::string file =
          dir_path + "/" + prefix + "." + block + ".g" + std::to_string(files.generation) + ".h5";
      {
        h5::Hid out(H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
        h5::Check(out.get(), "create episode block file " + file);
        h5::WriteFloats(out.get(), "floats", data[b], sizes[b]);
      }
      SyncToDisk(file, O_RDONLY);  // before the checkpoint that links it is renamed into place
      if (!files.file[b].empty()) files.replaced.push_back(files.file[b]);
      files.file[b] = file;
      files.changed[b] = 0;
      files.digest[b] = Digest64(data[b], sizes[b] * sizeof(float));
      ++files.written;
    }
    // Linked by the name relative to the checkpoint's folder (as `dir` is), so the folder can
    // move; the digest lets a resume check the block file is the one that was saved.
    const std::string file_name = fs::path(files.file[b]).filename().string();
    const std::string target = dir.front() == '/' ? files.file[b] : dir + "/" + file_name;
    h5::Check(H5Lcreate_external(target.c_str(), "floats", group_, block.c_str(), H5P_DEFAULT,
                                 H5P_DEFAULT),
              "link episode block " + std::to_string(b) + " to " + files.file[b]);
    h5::WriteAttribute(group_, block + "_digest", AsStored(files.digest[b]));
  }
  SyncToDisk(dir_path, O_RDONLY | O_DIRECTORY);  // the new files' names
}

}  // namespace im3hrl::engine
