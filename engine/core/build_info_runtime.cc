#include <gnu/libc-version.h>
#include <hdf5.h>
#include <unistd.h>

#include <fstream>
#include <string>

#include "engine/core/build_info.h"

namespace im3hrl::engine {

std::string BuildFingerprint() {
  const BuildInfo& b = GetBuildInfo();
  return std::string("im3hrl ") + b.git_commit + " (" + b.git_state + ") " + b.compiler + " " +
         b.build_type + " [" + b.flags + "] isa=" + b.isa + " eigen=" + b.eigen_version +
         " simbody=" + b.simbody_version + " hdf5=" + b.hdf5_version +
         " toml++=" + b.tomlplusplus_version + " cli11=" + b.cli11_version +
         " onednn=" + b.onednn_version;
}

std::string RuntimeHdf5Version() {
  unsigned major = 0, minor = 0, release = 0;
  H5get_libversion(&major, &minor, &release);
  return std::to_string(major) + "." + std::to_string(minor) + "." + std::to_string(release);
}

std::string GlibcVersion() { return gnu_get_libc_version(); }

std::string HostName() {
  char name[256] = {0};
  if (gethostname(name, sizeof(name) - 1) != 0) return "unknown";
  return name;
}

std::string CpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const size_t colon = line.find(':');
      if (colon != std::string::npos) return line.substr(colon + 2);
    }
  }
  return "unknown";
}

}  // namespace im3hrl::engine
