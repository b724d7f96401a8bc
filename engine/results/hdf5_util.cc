#include "engine/results/hdf5_util.h"

#include <limits>
#include <stdexcept>

namespace im3hrl::engine::h5 {
namespace {

// Opens attribute `name` of `object` and checks that it holds exactly one value.
Hid OpenScalarAttribute(hid_t object, const std::string& name) {
  Hid attr(H5Aopen(object, name.c_str(), H5P_DEFAULT), H5Aclose);
  Check(attr.get(), "open attribute " + name);
  Hid space(H5Aget_space(attr.get()), H5Sclose);
  if (H5Sget_simple_extent_npoints(space.get()) != 1) {
    throw std::runtime_error("HDF5 attribute " + name + " is not a single value");
  }
  return attr;
}

// The element count of a dataspace of rank <= 2, or throws naming `name`.
int64_t CheckedPoints(hid_t space, const std::string& name, int max_rank) {
  const int rank = H5Sget_simple_extent_ndims(space);
  Check(rank, "rank of " + name);
  if (rank > max_rank) {
    throw std::runtime_error("HDF5 dataset " + name + " has rank " + std::to_string(rank) +
                             ", expected at most " + std::to_string(max_rank));
  }
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  Check(n, "size of " + name);
  if (n > kMaxReadElements) {
    throw std::runtime_error("HDF5 dataset " + name + " declares " + std::to_string(n) +
                             " elements, more than a result file can hold (" +
                             std::to_string(kMaxReadElements) + ")");
  }
  return n;
}

hid_t NativeType(ElementType type) {
  switch (type) {
    case ElementType::kFloat32:
      return H5T_NATIVE_FLOAT;
    case ElementType::kInt64:
      return H5T_NATIVE_INT64;
    case ElementType::kInt32:
      return H5T_NATIVE_INT32;
  }
  return H5T_NATIVE_FLOAT;
}

hid_t FileType(ElementType type) {
  switch (type) {
    case ElementType::kFloat32:
      return H5T_IEEE_F32LE;
    case ElementType::kInt64:
      return H5T_STD_I64LE;
    case ElementType::kInt32:
      return H5T_STD_I32LE;
  }
  return H5T_IEEE_F32LE;
}

Hid Utf8StringType() {
  Hid type(H5Tcopy(H5T_C_S1), H5Tclose);
  Check(type.get(), "string type");
  Check(H5Tset_size(type.get(), H5T_VARIABLE), "string type size");
  Check(H5Tset_cset(type.get(), H5T_CSET_UTF8), "string type charset");
  return type;
}

}  // namespace

Hid& Hid::operator=(Hid&& other) noexcept {
  if (this != &other) {
    Reset();
    id_ = other.id_;
    close_ = other.close_;
    other.id_ = -1;
  }
  return *this;
}

void Hid::Reset() {
  if (id_ >= 0 && close_ != nullptr) close_(id_);
  id_ = -1;
}

bool Hid::Close() {
  const bool ok = id_ < 0 || close_ == nullptr || close_(id_) >= 0;
  id_ = -1;
  return ok;
}

std::string LastOsReason() {
  // The sec2 driver words a failed system call as "..., errno = 28, error message = 'No space
  // left on device', ...": that quoted text is the reason a user can act on.
  std::string reason;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_UPWARD,
      [](unsigned, const H5E_error2_t* error, void* out) -> herr_t {
        const std::string desc = error->desc ? error->desc : "";
        const std::string key = "error message = '";
        const size_t at = desc.find(key);
        if (at != std::string::npos) {
          const size_t end = desc.find('\'', at + key.size());
          *static_cast<std::string*>(out) = desc.substr(at + key.size(), end - at - key.size());
        }
        return 0;
      },
      &reason);
  return reason.empty() ? "" : " (" + reason + ")";
}

void Check(int64_t status, const std::string& what) {
  if (status < 0) throw std::runtime_error("HDF5 error: " + what + LastOsReason());
}

void SilenceErrorStack() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

Hid CreateGroup(hid_t parent, const std::string& name) {
  Hid lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  Check(H5Pset_create_intermediate_group(lcpl.get(), 1), "link property list");
  // Track creation order so that readers list methods and seeds in the order the spec gave.
  Hid gcpl(H5Pcreate(H5P_GROUP_CREATE), H5Pclose);
  Check(H5Pset_link_creation_order(gcpl.get(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED),
        "group creation order");
  Hid group(H5Gcreate2(parent, name.c_str(), lcpl.get(), gcpl.get(), H5P_DEFAULT), H5Gclose);
  Check(group.get(), "create group " + name);
  return group;
}

Hid OpenGroup(hid_t parent, const std::string& name) {
  Hid group(H5Gopen2(parent, name.c_str(), H5P_DEFAULT), H5Gclose);
  Check(group.get(), "open group " + name);
  return group;
}

std::vector<std::string> ChildNames(hid_t group) {
  H5G_info_t info;
  Check(H5Gget_info(group, &info), "group info");
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    // Creation order when the group tracks it (ours do), name order otherwise.
    H5_index_t index = H5_INDEX_CRT_ORDER;
    ssize_t size = H5Lget_name_by_idx(group, ".", index, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (size < 0) {
      index = H5_INDEX_NAME;
      size = H5Lget_name_by_idx(group, ".", index, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    }
    Check(size, "link name");
    std::string name(static_cast<size_t>(size), '\0');
    H5Lget_name_by_idx(group, ".", index, H5_ITER_INC, i, name.data(), name.size() + 1,
                       H5P_DEFAULT);
    names.push_back(name);
  }
  return names;
}

bool Exists(hid_t parent, const std::string& path) {
  // Check each component: H5Lexists fails on a missing intermediate group.
  size_t pos = 0;
  while (true) {
    const size_t next = path.find('/', pos);
    const std::string prefix = path.substr(0, next);
    if (!prefix.empty() && H5Lexists(parent, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (next == std::string::npos) return true;
    pos = next + 1;
  }
}

namespace {

// Copies one attribute of any type and shape; variable-length members are reclaimed after.
herr_t CopyAttribute(hid_t from, const char* name, const H5A_info_t*, void* to) {
  Hid attr(H5Aopen(from, name, H5P_DEFAULT), H5Aclose);
  if (!attr) return -1;
  Hid type(H5Aget_type(attr.get()), H5Tclose);
  Hid space(H5Aget_space(attr.get()), H5Sclose);
  const hssize_t points = H5Sget_simple_extent_npoints(space.get());
  if (!type || !space || points < 0) return -1;
  std::vector<unsigned char> buffer(H5Tget_size(type.get()) * static_cast<size_t>(points));
  if (H5Aread(attr.get(), type.get(), buffer.data()) < 0) return -1;
  Hid copy(
      H5Acreate2(*static_cast<hid_t*>(to), name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
      H5Aclose);
  const herr_t written = copy ? H5Awrite(copy.get(), type.get(), buffer.data()) : -1;
  H5Dvlen_reclaim(type.get(), space.get(), H5P_DEFAULT, buffer.data());
  return written < 0 ? -1 : 0;
}

}  // namespace

void CopyAttributes(hid_t from, hid_t to, const std::string& what) {
  hid_t target = to;
  Check(H5Aiterate2(from, H5_INDEX_CRT_ORDER, H5_ITER_INC, nullptr, CopyAttribute, &target),
        "copy the attributes of " + what);
}

void CopyTree(hid_t from, const std::string& name, hid_t to, const std::string& what) {
  // H5Oopen would follow a soft or external link (to another file, or round in a cycle) where
  // H5Ocopy kept it a link; result files have none, so one is refused.
  H5L_info_t link;
  Check(H5Lget_info(from, name.c_str(), &link, H5P_DEFAULT), "look up " + what);
  if (link.type != H5L_TYPE_HARD) {
    throw std::runtime_error(what +
                             " is a soft or external link; result files hold only plain "
                             "groups and datasets");
  }
  Hid object(H5Oopen(from, name.c_str(), H5P_DEFAULT), H5Oclose);
  Check(object.get(), "open " + what);
  if (H5Iget_type(object.get()) != H5I_GROUP) {
    Check(H5Ocopy(from, name.c_str(), to, name.c_str(), H5P_DEFAULT, H5P_DEFAULT), "copy " + what);
    return;
  }
  Hid target = CreateGroup(to, name);
  CopyAttributes(object.get(), target.get(), what);
  for (const std::string& child : ChildNames(object.get())) {
    CopyTree(object.get(), child, target.get(), what + "/" + child);
  }
}

void CopyFileCompacted(const std::string& from, const std::string& to,
                       const std::function<void(hid_t root)>& finish) {
  Hid source(H5Fopen(from.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  Check(source.get(), "open " + from);
  Hid fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  // The source's format (SWMR wrote it with the latest), so readers see the same objects.
  Check(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_LATEST, H5F_LIBVER_LATEST), "libver");
  Hid target(H5Fcreate(to.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose);
  Check(target.get(), "create " + to);
  {
    Hid source_root = OpenGroup(source.get(), "/");
    Hid target_root = OpenGroup(target.get(), "/");
    CopyAttributes(source_root.get(), target_root.get(), from);
    // CopyTree rather than H5Ocopy, so a trial group that one day holds more than 8 attributes
    // does not crash every run at its end.
    for (const std::string& name : ChildNames(source_root.get())) {
      CopyTree(source_root.get(), name, target_root.get(), name + " of " + from + " to " + to);
    }
    if (finish) finish(target_root.get());
  }
  Check(H5Fflush(target.get(), H5F_SCOPE_GLOBAL), "flush " + to);
  if (!target.Close()) throw std::runtime_error("HDF5 error: close " + to + LastOsReason());
}

void WriteAttribute(hid_t object, const std::string& name, const std::string& value) {
  if (H5Aexists(object, name.c_str()) > 0) Check(H5Adelete(object, name.c_str()), "delete " + name);
  Hid type = Utf8StringType();
  Hid space(H5Screate(H5S_SCALAR), H5Sclose);
  Hid attr(H5Acreate2(object, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
           H5Aclose);
  Check(attr.get(), "create attribute " + name);
  const char* data = value.c_str();
  Check(H5Awrite(attr.get(), type.get(), &data), "write attribute " + name);
}

void WriteAttribute(hid_t object, const std::string& name, int64_t value) {
  if (H5Aexists(object, name.c_str()) > 0) Check(H5Adelete(object, name.c_str()), "delete " + name);
  Hid space(H5Screate(H5S_SCALAR), H5Sclose);
  Hid attr(H5Acreate2(object, name.c_str(), H5T_STD_I64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
           H5Aclose);
  Check(attr.get(), "create attribute " + name);
  Check(H5Awrite(attr.get(), H5T_NATIVE_INT64, &value), "write attribute " + name);
}

void WriteAttribute(hid_t object, const std::string& name, double value) {
  if (H5Aexists(object, name.c_str()) > 0) Check(H5Adelete(object, name.c_str()), "delete " + name);
  Hid space(H5Screate(H5S_SCALAR), H5Sclose);
  Hid attr(H5Acreate2(object, name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
           H5Aclose);
  Check(attr.get(), "create attribute " + name);
  Check(H5Awrite(attr.get(), H5T_NATIVE_DOUBLE, &value), "write attribute " + name);
}

std::string ReadStringAttribute(hid_t object, const std::string& name) {
  Hid attr = OpenScalarAttribute(object, name);
  Hid stored(H5Aget_type(attr.get()), H5Tclose);
  if (H5Tget_class(stored.get()) != H5T_STRING || H5Tis_variable_str(stored.get()) <= 0) {
    throw std::runtime_error("HDF5 attribute " + name + " is not a variable-length string");
  }
  Hid type = Utf8StringType();
  char* data = nullptr;
  Check(H5Aread(attr.get(), type.get(), &data), "read attribute " + name);
  std::string value = data ? data : "";
  Hid space(H5Aget_space(attr.get()), H5Sclose);
  H5Dvlen_reclaim(type.get(), space.get(), H5P_DEFAULT, &data);
  return value;
}

int64_t ReadInt64Attribute(hid_t object, const std::string& name) {
  Hid attr = OpenScalarAttribute(object, name);
  Hid stored(H5Aget_type(attr.get()), H5Tclose);
  if (H5Tget_class(stored.get()) != H5T_INTEGER) {
    throw std::runtime_error("HDF5 attribute " + name + " is not an integer");
  }
  int64_t value = 0;
  Check(H5Aread(attr.get(), H5T_NATIVE_INT64, &value), "read attribute " + name);
  return value;
}

double ReadDoubleAttribute(hid_t object, const std::string& name) {
  Hid attr = OpenScalarAttribute(object, name);
  Hid stored(H5Aget_type(attr.get()), H5Tclose);
  if (H5Tget_class(stored.get()) != H5T_FLOAT && H5Tget_class(stored.get()) != H5T_INTEGER) {
    throw std::runtime_error("HDF5 attribute " + name + " is not a number");
  }
  double value = 0;
  Check(H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &value), "read attribute " + name);
  return value;
}

void WriteStrings(hid_t parent, const std::string& name, const std::vector<std::string>& values) {
  Hid type = Utf8StringType();
  const hsize_t n = values.size();
  Hid space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  Hid dataset(H5Dcreate2(parent, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT,
                         H5P_DEFAULT),
              H5Dclose);
  Check(dataset.get(), "create dataset " + name);
  std::vector<const char*> pointers;
  for (const std::string& v : values) pointers.push_back(v.c_str());
  if (n > 0) {
    Check(H5Dwrite(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, pointers.data()),
          "write dataset " + name);
  }
}

void WriteInts(hid_t parent, const std::string& name, const std::vector<int32_t>& values) {
  const hsize_t n = values.size();
  Hid space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  Hid dataset(H5Dcreate2(parent, name.c_str(), H5T_STD_I32LE, space.get(), H5P_DEFAULT, H5P_DEFAULT,
                         H5P_DEFAULT),
              H5Dclose);
  Check(dataset.get(), "create dataset " + name);
  if (n > 0) {
    Check(H5Dwrite(dataset.get(), H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
          "write dataset " + name);
  }
}

std::vector<std::string> ReadStrings(hid_t parent, const std::string& name) {
  Hid dataset(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), H5Dclose);
  Check(dataset.get(), "open dataset " + name);
  Hid stored(H5Dget_type(dataset.get()), H5Tclose);
  if (H5Tget_class(stored.get()) != H5T_STRING || H5Tis_variable_str(stored.get()) <= 0) {
    throw std::runtime_error("HDF5 dataset " + name + " is not of variable-length strings");
  }
  Hid space(H5Dget_space(dataset.get()), H5Sclose);
  // Rank checked before asking for the dimensions: a rank-2 answer would overrun `n`.
  const hsize_t n = static_cast<hsize_t>(CheckedPoints(space.get(), name, 1));
  Hid type = Utf8StringType();
  std::vector<char*> data(n, nullptr);
  std::vector<std::string> values;
  if (n == 0) return values;
  Check(H5Dread(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()),
        "read dataset " + name);
  for (char* s : data) values.emplace_back(s ? s : "");
  H5Dvlen_reclaim(type.get(), space.get(), H5P_DEFAULT, data.data());
  return values;
}

namespace {

void WriteVector(hid_t parent, const std::string& name, hid_t file_type, hid_t memory_type,
                 const void* data, size_t n) {
  const hsize_t size = n;
  Hid space(H5Screate_simple(1, &size, nullptr), H5Sclose);
  Hid dataset(H5Dcreate2(parent, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT,
                         H5P_DEFAULT),
              H5Dclose);
  Check(dataset.get(), "create dataset " + name);
  if (n > 0) {
    Check(H5Dwrite(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data),
          "write dataset " + name);
  }
}

template <typename T>
std::vector<T> ReadVector(hid_t parent, const std::string& name, hid_t memory_type) {
  Hid dataset(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), H5Dclose);
  Check(dataset.get(), "open dataset " + name);
  Hid type(H5Dget_type(dataset.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_FLOAT || H5Tget_size(type.get()) != sizeof(T)) {
    throw std::runtime_error("HDF5 dataset " + name + " is not " +
                             (sizeof(T) == 4 ? "float32" : "float64"));
  }
  Hid space(H5Dget_space(dataset.get()), H5Sclose);
  const int64_t n = CheckedPoints(space.get(), name, 1);
  std::vector<T> values(static_cast<size_t>(n));
  if (n > 0) {
    Check(H5Dread(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
          "read dataset " + name);
  }
  return values;
}

}  // namespace

void WriteFloats(hid_t parent, const std::string& name, const float* data, size_t n) {
  WriteVector(parent, name, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, data, n);
}

void WriteDoubles(hid_t parent, const std::string& name, const double* data, size_t n) {
  WriteVector(parent, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, data, n);
}

std::vector<float> ReadFloats(hid_t parent, const std::string& name) {
  return ReadVector<float>(parent, name, H5T_NATIVE_FLOAT);
}

std::vector<double> ReadDoubles(hid_t parent, const std::string& name) {
  return ReadVector<double>(parent, name, H5T_NATIVE_DOUBLE);
}

void WriteMatrix(hid_t parent, const std::string& name, ElementType type,
                 const std::vector<double>& values, int rank, size_t cols) {
  const bool whole_rows = rank == 1 || (cols == 0 ? values.empty() : values.size() % cols == 0);
  if (!whole_rows) throw std::logic_error("dataset " + name + ": values do not fill whole rows");
  const hsize_t dims[2] = {rank == 1 || cols == 0 ? values.size() : values.size() / cols, cols};
  Hid space(H5Screate_simple(rank, dims, nullptr), H5Sclose);
  Hid dataset(H5Dcreate2(parent, name.c_str(), FileType(type), space.get(), H5P_DEFAULT,
                         H5P_DEFAULT, H5P_DEFAULT),
              H5Dclose);
  Check(dataset.get(), "create dataset " + name);
  if (!values.empty()) {
    Check(H5Dwrite(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
          "write dataset " + name);
  }
}

AppendableDataset::AppendableDataset(hid_t parent, const std::string& name, ElementType type,
                                     int cols)
    : type_(type), cols_(cols), name_(name) {
  const int rank = cols > 0 ? 2 : 1;
  const hsize_t dims[2] = {0, static_cast<hsize_t>(cols)};
  const hsize_t max_dims[2] = {H5S_UNLIMITED, static_cast<hsize_t>(cols)};
  // 256 rows per chunk: a few KiB for curves, so a long run does not bloat the chunk index.
  const hsize_t chunk[2] = {256, static_cast<hsize_t>(cols > 0 ? cols : 1)};
  Hid space(H5Screate_simple(rank, dims, max_dims), H5Sclose);
  Hid dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  Check(H5Pset_chunk(dcpl.get(), rank, chunk), "chunk " + name);
  Check(H5Pset_shuffle(dcpl.get()), "shuffle " + name);
  Check(H5Pset_deflate(dcpl.get(), 4), "deflate " + name);
  dataset_ = Hid(H5Dcreate2(parent, name.c_str(), FileType(type), space.get(), H5P_DEFAULT,
                            dcpl.get(), H5P_DEFAULT),
                 H5Dclose);
  Check(dataset_.get(), "create dataset " + name);
}

void AppendableDataset::Append(const void* row) {
  const int rank = cols_ > 0 ? 2 : 1;
  const hsize_t new_dims[2] = {static_cast<hsize_t>(rows_ + 1), static_cast<hsize_t>(cols_)};
  Check(H5Dset_extent(dataset_.get(), new_dims), "extend " + name_);
  Hid file_space(H5Dget_space(dataset_.get()), H5Sclose);
  const hsize_t start[2] = {static_cast<hsize_t>(rows_), 0};
  const hsize_t count[2] = {1, static_cast<hsize_t>(cols_ > 0 ? cols_ : 1)};
  Check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr),
        "select " + name_);
  Hid memory_space(H5Screate_simple(rank, count, nullptr), H5Sclose);
  Check(H5Dwrite(dataset_.get(), NativeType(type_), memory_space.get(), file_space.get(),
                 H5P_DEFAULT, row),
        "append to " + name_);
  ++rows_;
}

std::vector<double> ReadAsDouble(hid_t parent, const std::string& name,
                                 std::vector<int64_t>* shape) {
  Hid dataset(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), H5Dclose);
  Check(dataset.get(), "open dataset " + name);
  Hid type(H5Dget_type(dataset.get()), H5Tclose);
  const H5T_class_t type_class = H5Tget_class(type.get());
  if (type_class != H5T_INTEGER && type_class != H5T_FLOAT) {
    throw std::runtime_error("HDF5 dataset " + name + " is not numeric");
  }
  Hid space(H5Dget_space(dataset.get()), H5Sclose);
  const int64_t total = CheckedPoints(space.get(), name, 2);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  std::vector<hsize_t> dims(rank > 0 ? rank : 1, 1);
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  if (shape) {
    shape->clear();
    for (int i = 0; i < rank; ++i) shape->push_back(static_cast<int64_t>(dims[i]));
  }
  std::vector<double> values(static_cast<size_t>(total));
  if (total > 0) {
    Check(H5Dread(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
          "read dataset " + name);
  }
  return values;
}

std::vector<int> ReadInts(hid_t parent, const std::string& name, int64_t expected) {
  {
    Hid dataset(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), H5Dclose);
    Check(dataset.get(), "open dataset " + name);
    Hid type(H5Dget_type(dataset.get()), H5Tclose);
    if (H5Tget_class(type.get()) != H5T_INTEGER) {
      throw std::runtime_error("HDF5 dataset " + name + " is not of integers");
    }
  }
  std::vector<int> out;
  for (double v : ReadAsDouble(parent, name)) {
    if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) {
      throw std::runtime_error("HDF5 dataset " + name + " holds a value outside int's range");
    }
    out.push_back(static_cast<int>(v));
  }
  if (expected >= 0 && static_cast<int64_t>(out.size()) != expected) {
    throw std::runtime_error("HDF5 dataset " + name + " has " + std::to_string(out.size()) +
                             " values, expected " + std::to_string(expected));
  }
  return out;
}

}  // namespace im3hrl::engine::h5
