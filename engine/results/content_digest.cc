#include "engine/results/content_digest.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "engine/results/hdf5_util.h"

namespace im3hrl::engine {
namespace {

constexpr uint64_t kPrime = 0x100000001b3ull;

void Mix(uint64_t& digest, const std::string& text) {
  digest = Digest64(text.data(), text.size(), digest);
}

// The values of an attribute or a dataset as bytes: numbers in their native layout, variable-
// length strings as their characters, each followed by a zero byte.
std::string Values(hid_t object, bool attribute, const std::string& what) {
  h5::Hid type(attribute ? H5Aget_type(object) : H5Dget_type(object), H5Tclose);
  h5::Hid space(attribute ? H5Aget_space(object) : H5Dget_space(object), H5Sclose);
  h5::Check(type.get(), "the type of " + what);
  h5::Check(space.get(), "the shape of " + what);
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  h5::Check(n, "the size of " + what);
  if (n > h5::kMaxReadElements * 16) throw std::runtime_error(what + " is implausibly large");
  const auto read = [&](hid_t memory_type, void* buffer) {
    const herr_t status = attribute
                              ? H5Aread(object, memory_type, buffer)
                              : H5Dread(object, memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer);
    h5::Check(status, "read " + what);
  };
  if (H5Tget_class(type.get()) == H5T_STRING && H5Tis_variable_str(type.get()) > 0) {
    // The stored character set: HDF5 does not convert between ASCII and UTF-8.
    h5::Hid memory_type(H5Tcopy(H5T_C_S1), H5Tclose);
    h5::Check(H5Tset_size(memory_type.get(), H5T_VARIABLE), "string type");
    h5::Check(H5Tset_cset(memory_type.get(), H5Tget_cset(type.get())), "string charset");
    std::vector<char*> strings(static_cast<size_t>(n), nullptr);
    if (n > 0) read(memory_type.get(), strings.data());
    std::string bytes;
    for (char* s : strings) {
      if (s != nullptr) bytes += s;
      bytes.push_back('\0');
    }
    if (n > 0) H5Dvlen_reclaim(memory_type.get(), space.get(), H5P_DEFAULT, strings.data());
    return bytes;
  }
  h5::Hid memory_type(H5Tget_native_type(type.get(), H5T_DIR_ASCEND), H5Tclose);
  h5::Check(memory_type.get(), "the native type of " + what);
  const size_t size = H5Tget_size(memory_type.get());
  std::string bytes(static_cast<size_t>(n) * size, '\0');
  if (n > 0) read(memory_type.get(), bytes.data());
  return bytes;
}

struct Visit {
  const std::vector<std::string>* skip;
  std::vector<ExternalLink>* links;
  uint64_t digest;
  std::string error;
};

void MixAttribute(hid_t object, const std::string& name, Visit& visit) {
  h5::Hid attribute(H5Aopen(object, name.c_str(), H5P_DEFAULT), H5Aclose);
  h5::Check(attribute.get(), "open attribute " + name);
  Mix(visit.digest, name);
  Mix(visit.digest, Values(attribute.get(), true, "attribute " + name));
}

void MixAttributes(hid_t object, Visit& visit, bool is_root) {
  std::vector<std::string> names;
  h5::Check(H5Aiterate2(
                object, H5_INDEX_NAME, H5_ITER_INC, nullptr,
                [](hid_t, const char* name, const H5A_info_t*, void* out) -> herr_t {
                  static_cast<std::vector<std::string>*>(out)->push_back(name);
                  return 0;
                },
                &names),
            "list attributes");
  for (const std::string& name : names) {
    if (is_root && std::find(visit.skip->begin(), visit.skip->end(), name) != visit.skip->end()) {
      continue;
    }
    MixAttribute(object, name, visit);
  }
}

herr_t MixLink(hid_t group, const char* name, const H5L_info_t* info, void* data) {
  Visit& visit = *static_cast<Visit*>(data);
  try {
    Mix(visit.digest, name);
    if (info->type == H5L_TYPE_EXTERNAL) {
      std::vector<char> value(info->u.val_size);
      h5::Check(H5Lget_val(group, name, value.data(), value.size(), H5P_DEFAULT),
                std::string("the target of ") + name);
      unsigned flags = 0;
      const char* file = nullptr;
      const char* object = nullptr;
      h5::Check(H5Lunpack_elink_val(value.data(), value.size(), &flags, &file, &object),
                std::string("the target of ") + name);
      const std::string target = file != nullptr ? file : "";
      Mix(visit.digest, target);
      if (visit.links != nullptr) {
        const std::string path = name;
        const size_t slash = path.find_last_of('/');
        visit.links->push_back({slash == std::string::npos ? "/" : "/" + path.substr(0, slash),
                                slash == std::string::npos ? path : path.substr(slash + 1),
                                target});
      }
      return 0;
    }
    if (info->type != H5L_TYPE_HARD) return 0;  // soft links: their names are mixed in
    h5::Hid object(H5Oopen(group, name, H5P_DEFAULT), H5Oclose);
    h5::Check(object.get(), std::string("open ") + name);
    MixAttributes(object.get(), visit, false);
    if (H5Iget_type(object.get()) == H5I_DATASET) {
      Mix(visit.digest, Values(object.get(), false, std::string("dataset ") + name));
    }
    return 0;
  } catch (const std::exception& e) {
    visit.error = e.what();
    return -1;
  }
}

}  // namespace

uint64_t Digest64(const void* data, size_t bytes, uint64_t seed) {
  const unsigned char* p = static_cast<const unsigned char*>(data);
  uint64_t h = seed ^ (static_cast<uint64_t>(bytes) * kPrime);
  size_t i = 0;
  for (; i + 8 <= bytes; i += 8) {
    uint64_t word;
    std::memcpy(&word, p + i, 8);
    h = (h ^ word) * kPrime;
  }
  for (; i < bytes; ++i) h = (h ^ p[i]) * kPrime;
  return h;
}

uint64_t ContentDigest(hid_t root, const std::vector<std::string>& skip,
                       std::vector<ExternalLink>* links) {
  Visit visit{&skip, links, 0xcbf29ce484222325ull, ""};
  MixAttributes(root, visit, true);
  // H5Lvisit recurses through hard links only: an external link is listed, not followed.
  if (H5Lvisit(root, H5_INDEX_NAME, H5_ITER_INC, MixLink, &visit) < 0) {
    throw std::runtime_error(visit.error.empty() ? "cannot read the file's contents" : visit.error);
  }
  return visit.digest;
}

}  // namespace im3hrl::engine
