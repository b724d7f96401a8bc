#include "sim/tools/action_csv.h"

#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "engine/core/check.h"

namespace im3hrl::sim::tools {
namespace {

std::string Trim(const std::string& s) {
  const size_t begin = s.find_first_not_of(" \t\r");
  if (begin == std::string::npos) return "";
  const size_t end = s.find_last_not_of(" \t\r");
  return s.substr(begin, end - begin + 1);
}

std::vector<std::string> SplitFields(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream row(line);
  std::string field;
  while (std::getline(row, field, ',')) fields.push_back(Trim(field));
  if (!line.empty() && line.back() == ',') fields.push_back("");
  return fields;
}

bool ParseNumber(const std::string& text, double& value) {
  if (text.empty()) return false;
  errno = 0;
  char* end = nullptr;
  value = std::strtod(text.c_str(), &end);
  return errno == 0 && end == text.c_str() + text.size() && std::isfinite(value);
}

}  // namespace

std::vector<arm::Action> ParseActionsCsv(std::istream& in, const std::string& source) {
  std::vector<arm::Action> actions;
  std::string raw;
  int line_number = 0;
  bool first_content_line = true;
  while (std::getline(in, raw)) {
    ++line_number;
    const std::string line = Trim(raw);
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> fields = SplitFields(line);
    const std::string where = source + ":" + std::to_string(line_number) + ": ";
    if (first_content_line) {
      first_content_line = false;
      bool any_number = false;
      double ignored;
      for (const std::string& f : fields) any_number |= ParseNumber(f, ignored);
      if (!any_number) continue;  // a header row
    }
    if (fields.size() != 4) {
      throw engine::InputError(where + "expected 4 comma-separated numbers (dx, dy, dz, " +
                               "gripper), got " + std::to_string(fields.size()) + " fields");
    }
    arm::Action a;
    for (int i = 0; i < 4; ++i) {
      if (!ParseNumber(fields[i], a[i])) {
        throw engine::InputError(where + "column " + std::to_string(i + 1) + ": \"" + fields[i] +
                                 "\" is not a finite number");
      }
    }
    actions.push_back(a);
  }
  if (in.bad()) throw engine::InputError(source + ": cannot read: " + std::strerror(errno));
  // Replaying nothing would look like a successful trace of the reset state alone.
  if (actions.empty()) {
    throw engine::InputError(
        source + ": no action rows (" +
        (line_number == 0 ? "the file is empty" : "only a header or comments") + ")");
  }
  return actions;
}

std::vector<arm::Action> ReadActionsCsv(const std::string& path) {
  struct stat st;
  if (stat(path.c_str(), &st) != 0) {
    throw engine::InputError("cannot open action file \"" + path + "\": " + std::strerror(errno));
  }
  if (S_ISDIR(st.st_mode)) {
    throw engine::InputError("cannot open action file \"" + path + "\": it is a directory");
  }
  std::ifstream in(path);
  if (!in) {
    throw engine::InputError("cannot open action file \"" + path + "\": " + std::strerror(errno));
  }
  return ParseActionsCsv(in, path);
}

}  // namespace im3hrl::sim::tools
