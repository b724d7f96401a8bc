#include "engine/core/team.h"

#include <cstring>
#include <stdexcept>

namespace im3hrl::engine {

int Team::machine() const {
  int m = 0;
  while (m + 1 < machines() && MachineRanks(m + 1).first <= rank()) ++m;
  return m;
}

// A team of one machine never exchanges between machines.
void Team::SendToNextMachine(const void* /*data*/, size_t /*bytes*/) {
  throw std::logic_error("this team has one machine: nothing goes to another");
}
void Team::ReceiveFromPreviousMachine(void* /*data*/, size_t /*bytes*/) {
  throw std::logic_error("this team has one machine: nothing comes from another");
}
void Team::BroadcastFromLastMachine(void* /*data*/, size_t /*bytes*/) {
  throw std::logic_error("this team has one machine: nothing goes to another");
}

void ByteWriter::PutFloats(const float* data, size_t count) {
  Put<uint64_t>(count);
  const char* p = reinterpret_cast<const char*>(data);
  out_.insert(out_.end(), p, p + sizeof(float) * count);
}

void ByteWriter::PutString(const std::string& s) {
  Put<uint64_t>(s.size());
  out_.insert(out_.end(), s.begin(), s.end());
}

void ByteReader::Take(void* out, size_t bytes) {
  if (static_cast<size_t>(end_ - p_) < bytes) {
    throw std::runtime_error("a message between ranks ends early (" + std::to_string(end_ - p_) +
                             " bytes left, " + std::to_string(bytes) + " wanted)");
  }
  if (bytes > 0) std::memcpy(out, p_, bytes);
  p_ += bytes;
}

void ByteReader::GetFloats(std::vector<float>& v) {
  const uint64_t count = Get<uint64_t>();
  if (count > static_cast<uint64_t>(end_ - p_) / sizeof(float)) {
    throw std::runtime_error("a message between ranks promises " + std::to_string(count) +
                             " floats in " + std::to_string(end_ - p_) + " bytes");
  }
  v.resize(count);
  GetFloats(v.data(), v.size());
}

std::string ByteReader::GetString() {
  const uint64_t length = Get<uint64_t>();
  if (length > static_cast<uint64_t>(end_ - p_)) {
    throw std::runtime_error("a message between ranks promises a string of " +
                             std::to_string(length) + " bytes in " + std::to_string(end_ - p_));
  }
  std::string s(length, '\0');
  Take(s.data(), s.size());
  return s;
}

}  // namespace im3hrl::engine
