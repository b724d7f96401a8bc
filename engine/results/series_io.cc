#include "engine/results/series_io.h"

#include "engine/core/check.h"
#include "engine/results/hdf5_util.h"

namespace im3hrl::engine {

void RequireHardLinks(hid_t parent, const std::string& path, const std::string& full) {
  for (size_t next = path.find('/');; next = path.find('/', next + 1)) {
    const std::string prefix = path.substr(0, next);
    if (H5Lexists(parent, prefix.c_str(), H5P_DEFAULT) <= 0) return;
    H5L_info_t info;
    if (H5Lget_info(parent, prefix.c_str(), &info, H5P_DEFAULT) < 0 || info.type != H5L_TYPE_HARD) {
      throw InputError(full + " is reached through a " +
                       (info.type == H5L_TYPE_EXTERNAL ? std::string("link to another file")
                                                       : std::string("soft link")) +
                       " (" + prefix + "); result files hold only plain groups and datasets");
    }
    if (next == std::string::npos) return;
  }
}

std::vector<double> ReadShaped(hid_t parent, const std::string& group_path, const std::string& name,
                               H5T_class_t type_class, int rank, size_t cols) {
  const std::string full = group_path + name;
  RequireHardLinks(parent, name, "dataset " + full);
  if (!h5::Exists(parent, name)) throw InputError("dataset " + full + " is missing");
  {
    h5::Hid dataset(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), H5Dclose);
    h5::Check(dataset.get(), "open dataset " + full);
    h5::Hid type(H5Dget_type(dataset.get()), H5Tclose);
    if (H5Tget_class(type.get()) != type_class) {
      throw InputError("dataset " + full + " is not of " +
                       (type_class == H5T_INTEGER ? "integers" : "floating-point numbers"));
    }
  }
  std::vector<int64_t> shape;
  std::vector<double> values;
  try {
    values = h5::ReadAsDouble(parent, name, &shape);
  } catch (const std::runtime_error& e) {
    throw InputError("dataset " + full + ": " + e.what());
  }
  const bool ok = static_cast<int>(shape.size()) == rank &&
                  (rank == 1 || static_cast<size_t>(shape[1]) == cols);
  if (!ok) {
    std::string got;
    for (size_t i = 0; i < shape.size(); ++i) got += (i ? " x " : "") + std::to_string(shape[i]);
    throw InputError("dataset " + full + " has shape (" + got + "), expected " +
                     (rank == 1 ? std::string("(rows)") : "(rows x " + std::to_string(cols) + ")"));
  }
  return values;
}

std::vector<double> ReadSeries(hid_t trial, const std::string& group_path, TrialSeries series,
                               size_t modules) {
  const SeriesSpec& s = kTrialSeries[series];
  return ReadShaped(trial, group_path, SeriesPath(s),
                    s.type == SeriesType::kFloat32 ? H5T_FLOAT : H5T_INTEGER, s.per_module ? 2 : 1,
                    s.per_module ? modules : 0);
}

h5::ElementType ElementTypeOf(SeriesType type) {
  switch (type) {
    case SeriesType::kInt64:
      return h5::ElementType::kInt64;
    case SeriesType::kInt32:
      return h5::ElementType::kInt32;
    case SeriesType::kFloat32:
      break;
  }
  return h5::ElementType::kFloat32;
}

void WriteSeries(hid_t trial, TrialSeries series, const std::vector<double>& values, int modules) {
  const SeriesSpec& s = kTrialSeries[series];
  const h5::Hid group =
      h5::Exists(trial, s.group) ? h5::OpenGroup(trial, s.group) : h5::CreateGroup(trial, s.group);
  h5::WriteMatrix(group.get(), s.name, ElementTypeOf(s.type), values, s.per_module ? 2 : 1,
                  static_cast<size_t>(modules));
}

}  // namespace im3hrl::engine
