#include "engine/core/state_archive.h"

#include <limits>

namespace im3hrl::engine {

void StateArchive::Value(const std::string& name, int& value) {
  int64_t v = value;
  Value(name, v);
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) {
    throw InputError(path() + "/" + name + " = " + std::to_string(v) + " is out of range");
  }
  value = static_cast<int>(v);
}

void StateArchive::Value(const std::string& name, bool& value) {
  int64_t v = value ? 1 : 0;
  Value(name, v);
  value = v != 0;
}

void StateArchive::List(const std::string& name, Eigen::VectorXf& v) {
  std::vector<float> values(v.data(), v.data() + v.size());
  List(name, values);
  if (loading()) v = Eigen::Map<const Eigen::VectorXf>(values.data(), Eigen::Index(values.size()));
}

void StateArchive::List(const std::string& name, std::vector<int64_t>& values) {
  std::vector<double> stored(values.begin(), values.end());
  List(name, stored);
  if (loading()) values.assign(stored.begin(), stored.end());
}

void StateArchive::Expect(const std::string& name, const std::vector<int>& values,
                          const std::string& what) {
  std::vector<int> saved = values;
  List(name, saved);
  if (loading() && saved != values) throw InputError(what);
}

}  // namespace im3hrl::engine
