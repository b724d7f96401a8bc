// engine/results/content_digest.h — a 64-bit digest of what an HDF5 file holds, for checking that
// a file the engine wrote (a checkpoint) reads back exactly as written. It covers every link's
// name, every attribute (name and value) and every dataset's values below a group, in name
// order; an external link contributes its target's name (the target file is checked on its
// own, by Digest64 over its values). Not a cryptographic hash: it catches damage, not an attack.
#pragma once

#include <hdf5.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace im3hrl::engine {

// FNV-1a over 8-byte words (and the tail's bytes), seeded; the length is mixed in.
uint64_t Digest64(const void* data, size_t bytes, uint64_t seed = 0xcbf29ce484222325ull);

struct ExternalLink {
  std::string group;   // the path of the group holding it ("/agent/replay")
  std::string name;    // the link's name in that group
  std::string target;  // the file it names, as stored
};

// The digest of everything below `root`, leaving out root's attributes named in `skip` (the
// digest itself, once stored). External links are listed in `links` (if given), not followed.
// Throws std::runtime_error if something cannot be read.
uint64_t ContentDigest(hid_t root, const std::vector<std::string>& skip,
                       std::vector<ExternalLink>* links = nullptr);

}  // namespace im3hrl::engine
