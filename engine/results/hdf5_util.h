// engine/results/hdf5_util.h — a thin RAII layer over the HDF5 C API.
// Hid closes its id with the right H5?close; failures throw std::runtime_error naming the object.
// AppendableDataset is a chunked, compressed, extendible (rows × cols) dataset that grows a
// row at a time; it is what every series of a result file is made of.
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace im3hrl::engine::h5 {

class Hid {
 public:
  Hid() = default;
  Hid(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Hid(Hid&& other) noexcept { *this = std::move(other); }
  Hid& operator=(Hid&& other) noexcept;
  Hid(const Hid&) = delete;
  Hid& operator=(const Hid&) = delete;
  ~Hid() { Reset(); }
  hid_t get() const { return id_; }
  explicit operator bool() const { return id_ >= 0; }
  void Reset();
  // Closes the id and returns whether the close succeeded (a file's close writes its metadata:
  // on a full disk it can fail after every write before it succeeded).
  bool Close();

 private:
  hid_t id_ = -1;
  herr_t (*close_)(hid_t) = nullptr;
};

// Throws with `what` if `status` < 0 (HDF5's error convention), adding the OS's reason when
// HDF5's error stack holds one ("HDF5 error: flush (No space left on device)").
void Check(int64_t status, const std::string& what);
// The OS error HDF5 recorded for the last failed call, as " (reason)", or "".
std::string LastOsReason();

// Readers refuse datasets with more elements than this: a corrupt or hostile file can declare
// dimensions whose buffer would not fit in memory (real series hold at most ~10^5 rows).
inline constexpr int64_t kMaxReadElements = int64_t{1} << 24;

// Silences HDF5's own error printing; our exceptions say what failed.
void SilenceErrorStack();

Hid CreateGroup(hid_t parent, const std::string& name);
Hid OpenGroup(hid_t parent, const std::string& name);
bool Exists(hid_t parent, const std::string& path);
std::vector<std::string> ChildNames(hid_t group);  // links of a group, in creation order

void WriteAttribute(hid_t object, const std::string& name, const std::string& value);
void WriteAttribute(hid_t object, const std::string& name, int64_t value);
void WriteAttribute(hid_t object, const std::string& name, double value);
// Scalar attributes only; another shape or type throws naming the attribute.
std::string ReadStringAttribute(hid_t object, const std::string& name);
int64_t ReadInt64Attribute(hid_t object, const std::string& name);
double ReadDoubleAttribute(hid_t object, const std::string& name);

// Small fixed datasets (written once).
void WriteStrings(hid_t parent, const std::string& name, const std::vector<std::string>& values);
void WriteInts(hid_t parent, const std::string& name, const std::vector<int32_t>& values);
std::vector<std::string> ReadStrings(hid_t parent, const std::string& name);
// A whole 1-D integer dataset (as WriteInts writes); throws for another type class, values
// outside int's range, or (expected >= 0) another number of values than `expected`.
std::vector<int> ReadInts(hid_t parent, const std::string& name, int64_t expected = -1);
// 1-D float32/float64 datasets (network parameters, optimiser and normaliser state), read back
// bit for bit; ReadFloats/ReadDoubles throw if the stored type is of another class or size.
void WriteFloats(hid_t parent, const std::string& name, const float* data, size_t n);
void WriteDoubles(hid_t parent, const std::string& name, const double* data, size_t n);
std::vector<float> ReadFloats(hid_t parent, const std::string& name);
std::vector<double> ReadDoubles(hid_t parent, const std::string& name);

// Writes a fresh copy of the file `from` at `to` (truncated): the root's attributes and every
// object below it (H5Ocopy, chunking and filters kept). Space that the source left unreclaimed
// — a SWMR writer's grown chunk indexes and freed blocks — is not copied. `finish`, if given,
// runs on the copy's root before it is closed (the final statuses of a run). Opens `from`
// read-only, so readers holding it do not stand in the way. Throws on failure, the close's
// included. Can crash inside libhdf5 on a full disk: callers run it isolated.
void CopyFileCompacted(const std::string& from, const std::string& to,
                       const std::function<void(hid_t root)>& finish = {});
// Copies every attribute of the object `from` onto `to` (which must not have them yet), any type
// and shape, in creation order while they are few (more than 8 are stored densely, where objects
// that do not track attribute creation order, as ours, give HDF5's order); `what` names `from` in
// errors.
void CopyAttributes(hid_t from, hid_t to, const std::string& what);
// Copies the object `name` under `from` to `name` under `to`: a group is recreated (as
// CreateGroup makes one), its attributes copied by CopyAttributes and its members by CopyTree;
// anything else (datasets) by H5Ocopy. Use it for groups that may hold more than 8 attributes:
// HDF5 1.10's H5Ocopy crashes on variable-length string attributes in dense storage. Soft and
// external links are refused. Throws on failure.
void CopyTree(hid_t from, const std::string& name, hid_t to, const std::string& what);

enum class ElementType { kFloat32, kInt64, kInt32 };

// A fixed dataset of `type` holding `values` (row-major): (rows) for rank 1, (rows × cols) for
// rank 2 (no values for cols == 0). HDF5 converts from double, exactly for integers below 2^53
// and for values that were floats.
void WriteMatrix(hid_t parent, const std::string& name, ElementType type,
                 const std::vector<double>& values, int rank, size_t cols);

class AppendableDataset {
 public:
  AppendableDataset() = default;
  // cols == 0 makes a 1-D dataset; otherwise (rows × cols).
  AppendableDataset(hid_t parent, const std::string& name, ElementType type, int cols);
  void Append(const void* row);  // one row of `cols` (or 1) elements of the dataset's type
  int64_t rows() const { return rows_; }

 private:
  Hid dataset_;
  ElementType type_ = ElementType::kFloat32;
  int cols_ = 0;
  int64_t rows_ = 0;
  std::string name_;
};

// Reads a whole numeric (integer or float) dataset as doubles (row-major) with its shape; for
// readers and tests. Throws for another type class or more than kMaxReadElements elements.
std::vector<double> ReadAsDouble(hid_t parent, const std::string& name,
                                 std::vector<int64_t>* shape = nullptr);

}  // namespace im3hrl::engine::h5
