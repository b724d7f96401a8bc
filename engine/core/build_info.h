// engine/core/build_info.h — the build fingerprint recorded in every result file.
// Generated at build time (cmake/GenerateBuildInfo.cmake) so the git commit is never stale.
#pragma once

#include <string>

namespace im3hrl::engine {

struct BuildInfo {
  const char* git_commit;  // "unknown" outside a git checkout
  const char* git_state;   // "clean", "dirty-<12 hex of the diff against HEAD>", or outside
                           // git "source-<12 hex of the sources' content>"
  const char* compiler;
  const char* flags;
  const char* build_type;
  const char* isa;
  const char* eigen_version;
  const char* simbody_version;
  const char* hdf5_version;
  const char* tomlplusplus_version;
  const char* cli11_version;
  const char* onednn_version;  // "none" in a build without the oneDNN backend
};

const BuildInfo& GetBuildInfo();

// One line, e.g. "im3hrl 0123abcd (clean) GNU-12.2.0 Release -O3 ... isa=x86-64-v3 eigen=3.4.0
// ...".
std::string BuildFingerprint();

// Versions that only the running process knows (HDF5 runtime library, glibc), and the host.
std::string RuntimeHdf5Version();
std::string GlibcVersion();
std::string HostName();
std::string CpuModel();

}  // namespace im3hrl::engine
