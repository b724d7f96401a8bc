// engine/core/team.h — the processes that run one trial together (`run --mpi data`). Each process
// (rank) owns a contiguous block of the trial's workers: it runs their episodes and computes
// their gradient chunks, and AllGather hands every block to every rank. All ranks then store
// the same episodes in the same slot order and sum the same chunk gradients in worker order,
// so every rank holds the same replay and networks and the numbers are those of one process.
// Everything else (selection, sampling, the optimiser steps, model training) runs on every rank
// alike. A trial without a team, or with a team of one, is the single-process trial. The ranks
// of one machine (a contiguous block of ranks) may share memory (ShareMemory): the chunk
// gradients then stay where they were computed, each rank sums its slice of its machine's, and
// machines pass each other only sums (engine/core/chunk_reducer.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace im3hrl::engine {

// Bytes that every rank of a team has mapped at once (Team::ShareMemory). The destructor unmaps
// this rank's view only; it is not collective.
class SharedMemory {
 public:
  virtual ~SharedMemory() = default;
  virtual char* data() = 0;
  virtual size_t size() const = 0;
};

class Team {
 public:
  virtual ~Team() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // Every rank's `bytes` bytes from `mine`, concatenated in rank order, into `all` on every
  // rank; `sizes` receives each rank's byte count. Every rank must call it, in the same order.
  virtual void AllGather(const void* mine, size_t bytes, std::vector<char>& all,
                         std::vector<size_t>& sizes) = 0;
  // In place: `data` holds size() consecutive blocks, rank r's of block_bytes[r] bytes; each
  // rank has filled its own, and afterwards every rank holds all of them (no copies through
  // message buffers: the chunk gradients of an update).
  virtual void AllGatherBlocks(void* data, const std::vector<size_t>& block_bytes) = 0;
  // Bytes this rank has received through AllGather and AllGatherBlocks so far (the volume).
  virtual int64_t bytes_received() const = 0;
  // Returns once every rank has called it; what any rank wrote to shared memory before its call
  // is visible to every rank after. Collective.
  virtual void Barrier() = 0;
  // `bytes` zero-filled bytes that every rank of this rank's machine reads and writes directly
  // (each machine its own); null where a machine does not give the memory, where the machines
  // are not contiguous rank blocks, or where sharing is off (the data then goes through
  // AllGatherBlocks). Collective: all ranks get memory or none.
  std::unique_ptr<SharedMemory> ShareMemory(size_t bytes) {
    return memory_sharing_ ? MapMemory(bytes) : nullptr;
  }

  // The machines, as contiguous blocks of ranks: machine m holds ranks MachineRanks(m) =
  // [first, last). One machine of every rank unless the team says otherwise.
  int machines() const { return machine_starts_.empty() ? 1 : int(machine_starts_.size()) - 1; }
  std::pair<int, int> MachineRanks(int m) const {
    if (machine_starts_.empty()) return {0, size()};
    return {machine_starts_[size_t(m)], machine_starts_[size_t(m) + 1]};
  }
  int machine() const;  // this rank's
  // Returns once every rank of this rank's machine has called it; shared memory as Barrier.
  virtual void MachineBarrier() { Barrier(); }
  // Between the first ranks of machines (each machine's leader), in machine order: the leader of
  // machine m sends `bytes` bytes to that of m + 1, which receives them; and the leader of the
  // last machine sends `bytes` bytes to every other leader. Only leaders call them, all alike.
  virtual void SendToNextMachine(const void* data, size_t bytes);
  virtual void ReceiveFromPreviousMachine(void* data, size_t bytes);
  virtual void BroadcastFromLastMachine(void* data, size_t bytes);
  // On by default; off, ranks on one machine exchange messages as ranks on several machines do
  // (`run --mpi data --no-shared-memory`). Set alike on every rank.
  void set_memory_sharing(bool on) { memory_sharing_ = on; }
  // What users of shared memory read of what other ranks wrote there: the traffic that messages
  // would otherwise carry, counted by those users (learners::Ddpg).
  void CountSharedRead(int64_t bytes) { shared_bytes_read_ += bytes; }
  int64_t shared_bytes_read() const { return shared_bytes_read_; }

  // Rank `rank`'s block of `count` items cut into size() contiguous blocks: [first, second).
  std::pair<int, int> Block(int count, int rank) const {
    return {static_cast<int>(int64_t{count} * rank / size()),
            static_cast<int>(int64_t{count} * (rank + 1) / size())};
  }
  std::pair<int, int> MyBlock(int count) const { return Block(count, rank()); }

 protected:
  virtual std::unique_ptr<SharedMemory> MapMemory(size_t /*bytes*/) { return nullptr; }
  // Each machine's first rank, in rank order, then size(); empty: one machine.
  void set_machine_starts(std::vector<int> starts) { machine_starts_ = std::move(starts); }

 private:
  std::vector<int> machine_starts_;
  bool memory_sharing_ = true;
  int64_t shared_bytes_read_ = 0;
};

// Whether this build has MPI (found at configure time: Open MPI from Debian).
bool HaveMpi();
// The MPI this build was compiled against ("Open MPI 4.1.4"), or "none".
std::string MpiLibrary();
// MPI's world as a Team (MPI_Init_thread, MPI_THREAD_SERIALIZED: trials call it from their own
// thread, one at a time); MPI_Finalize when it is destroyed. Throws InputError in a build without
// MPI. At most one per process. Its machines are those MPI reports (MPI-3's shared-memory split),
// or with `ranks_per_machine` > 0 every that many consecutive ranks (one machine posing as
// several, to try the machines' exchange on one).
std::unique_ptr<Team> StartMpiTeam(int* argc, char*** argv, int ranks_per_machine = 0);

// A flat byte stream for what ranks exchange (episodes, chunk gradients): written in order,
// read back in the same order; reading past the end throws std::runtime_error.
class ByteWriter {
 public:
  explicit ByteWriter(std::vector<char>& out) : out_(out) {}
  template <typename T>
  void Put(const T& value) {
    const char* p = reinterpret_cast<const char*>(&value);
    out_.insert(out_.end(), p, p + sizeof(T));
  }
  void PutFloats(const float* data, size_t count);
  void PutFloats(const std::vector<float>& v) { PutFloats(v.data(), v.size()); }
  void PutString(const std::string& s);

 private:
  std::vector<char>& out_;
};

class ByteReader {
 public:
  ByteReader(const char* data, size_t size) : p_(data), end_(data + size) {}
  template <typename T>
  T Get() {
    T value;
    Take(&value, sizeof(T));
    return value;
  }
  void GetFloats(float* data, size_t count) { Take(data, sizeof(float) * count); }
  void GetFloats(std::vector<float>& v);  // a count, then the values (as PutFloats(vector))
  std::string GetString();

 private:
  void Take(void* out, size_t bytes);
  const char* p_;
  const char* end_;
};

}  // namespace im3hrl::engine
