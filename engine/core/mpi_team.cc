// MPI's world as a Team (built only when CMake finds MPI; engine/core/no_mpi_team.cc otherwise).
#include <fcntl.h>
#include <mpi.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/core/check.h"
#include "engine/core/team.h"

namespace im3hrl::engine {
namespace {

void Check(int code, const char* what) {
  if (code != MPI_SUCCESS) {
    char text[MPI_MAX_ERROR_STRING];
    int length = 0;
    MPI_Error_string(code, text, &length);
    throw std::runtime_error(std::string(what) + " failed: " + std::string(text, length));
  }
}

// A POSIX shared-memory object's mapping. The object's name is unlinked as soon as every rank
// has mapped it, so the memory goes when the last rank unmaps it (or dies).
class PosixSharedMemory final : public SharedMemory {
 public:
  PosixSharedMemory(char* data, size_t size) : data_(data), size_(size) {}
  ~PosixSharedMemory() override { munmap(data_, size_); }
  char* data() override { return data_; }
  size_t size() const override { return size_; }

 private:
  char* data_;
  size_t size_;
};

// Maps `name` (`create`: makes it first, `bytes` long, zero-filled); null where it fails.
char* MapShared(const std::string& name, size_t bytes, bool create) {
  const int fd = shm_open(name.c_str(), create ? O_RDWR | O_CREAT | O_EXCL : O_RDWR, 0600);
  if (fd < 0) return nullptr;
  // posix_fallocate reserves the pages now: a full /dev/shm fails here, not with SIGBUS later.
  // The others check the size: a name taken by something else must not be mapped short.
  struct stat info {};
  const bool sized = create ? ftruncate(fd, static_cast<off_t>(bytes)) == 0 &&
                                  posix_fallocate(fd, 0, static_cast<off_t>(bytes)) == 0
                            : fstat(fd, &info) == 0 && static_cast<size_t>(info.st_size) >= bytes;
  void* p = sized ? mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0) : MAP_FAILED;
  close(fd);
  if (p == MAP_FAILED) {
    if (create) shm_unlink(name.c_str());  // not left behind in /dev/shm
    return nullptr;
  }
  return static_cast<char*>(p);
}

class MpiTeam final : public Team {
 public:
  explicit MpiTeam(int ranks_per_machine) {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    // Errors come back as codes (Check throws), rather than aborting the job silently.
    MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
    // Each rank's machine: MPI-3's shared-memory split of the world, or blocks of ranks posing
    // as machines. Ordered by world rank within each.
    if (ranks_per_machine > 0) {
      Check(MPI_Comm_split(MPI_COMM_WORLD, rank_ / ranks_per_machine, rank_, &machine_),
            "MPI_Comm_split");
    } else {
      Check(MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, rank_, MPI_INFO_NULL,
                                &machine_),
            "MPI_Comm_split_type");
    }
    MPI_Comm_set_errhandler(machine_, MPI_ERRORS_RETURN);
    MPI_Comm_rank(machine_, &machine_rank_);
    // The machines are contiguous rank blocks where every rank's machine begins at a rank that
    // begins a machine and goes on to it; otherwise (ranks dealt out round-robin over the nodes)
    // nothing is shared and everything goes as messages.
    int first = rank_;
    Check(MPI_Allreduce(MPI_IN_PLACE, &first, 1, MPI_INT, MPI_MIN, machine_), "MPI_Allreduce");
    std::vector<int> firsts(size_t(size_), 0);
    Check(MPI_Allgather(&first, 1, MPI_INT, firsts.data(), 1, MPI_INT, MPI_COMM_WORLD),
          "MPI_Allgather of the machines");
    std::vector<int> starts;
    for (int r = 0; r < size_; ++r) {
      if (firsts[size_t(r)] == r) {
        starts.push_back(r);
      } else if (r == 0 || firsts[size_t(r)] != firsts[size_t(r) - 1]) {
        contiguous_ = false;
      }
    }
    starts.push_back(size_);
    if (contiguous_) set_machine_starts(starts);
    Check(MPI_Comm_split(MPI_COMM_WORLD, machine_rank_ == 0 ? 0 : MPI_UNDEFINED, rank_, &leaders_),
          "MPI_Comm_split of the machines' first ranks");
    if (leaders_ != MPI_COMM_NULL) MPI_Comm_set_errhandler(leaders_, MPI_ERRORS_RETURN);
  }
  ~MpiTeam() override {
    if (leaders_ != MPI_COMM_NULL) MPI_Comm_free(&leaders_);
    MPI_Comm_free(&machine_);
    MPI_Finalize();
  }

  void Barrier() override {
    std::atomic_thread_fence(std::memory_order_seq_cst);
    Check(MPI_Barrier(MPI_COMM_WORLD), "MPI_Barrier");
    std::atomic_thread_fence(std::memory_order_seq_cst);
  }
  void MachineBarrier() override {
    std::atomic_thread_fence(std::memory_order_seq_cst);
    Check(MPI_Barrier(machine_), "MPI_Barrier of a machine");
    std::atomic_thread_fence(std::memory_order_seq_cst);
  }

  // The leaders' communicator ranks them by machine (split by world rank).
  void SendToNextMachine(const void* data, size_t bytes) override {
    InPieces(bytes, [&](size_t at, int count) {
      Check(MPI_Send(static_cast<const char*>(data) + at, count, MPI_BYTE, machine() + 1, 0,
                     leaders_),
            "MPI_Send to the next machine");
    });
  }
  void ReceiveFromPreviousMachine(void* data, size_t bytes) override {
    InPieces(bytes, [&](size_t at, int count) {
      Check(MPI_Recv(static_cast<char*>(data) + at, count, MPI_BYTE, machine() - 1, 0, leaders_,
                     MPI_STATUS_IGNORE),
            "MPI_Recv from the previous machine");
    });
    received_ += static_cast<int64_t>(bytes);
  }
  void BroadcastFromLastMachine(void* data, size_t bytes) override {
    const int last = machines() - 1;
    InPieces(bytes, [&](size_t at, int count) {
      Check(MPI_Bcast(static_cast<char*>(data) + at, count, MPI_BYTE, last, leaders_),
            "MPI_Bcast from the last machine");
    });
    if (machine() != last) received_ += static_cast<int64_t>(bytes);
  }

  std::unique_ptr<SharedMemory> MapMemory(size_t bytes) override {
    if (!contiguous_ || size_ == 1 || bytes == 0) return nullptr;
    // Each machine's first rank makes the object under a name of its own (process id, a count),
    // the machine's others map it by that name; every rank then says whether it has it, and all
    // keep theirs or none does.
    char name[64] = {};
    char* data = nullptr;
    if (machine_rank_ == 0) {
      // The clock too: a stale object of an earlier process with this pid must not collide.
      const auto now = std::chrono::steady_clock::now().time_since_epoch().count();
      std::snprintf(name, sizeof(name), "/im3hrl-%ld-%d-%llx", static_cast<long>(getpid()),
                    shared_++, static_cast<unsigned long long>(now));
      data = MapShared(name, bytes, true);
      if (data == nullptr) name[0] = '\0';
    }
    Check(MPI_Bcast(name, sizeof(name), MPI_CHAR, 0, machine_), "MPI_Bcast");
    if (machine_rank_ != 0 && name[0] != '\0') data = MapShared(name, bytes, false);
    int mine = data != nullptr ? 1 : 0, all = 0;
    Check(MPI_Allreduce(&mine, &all, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD), "MPI_Allreduce");
    if (machine_rank_ == 0 && name[0] != '\0') shm_unlink(name);  // all have tried to map it
    if (all == 0) {
      if (data != nullptr) munmap(data, bytes);
      if (rank_ == 0) {
        std::fprintf(stderr,
                     "MPI: no shared memory of %zu bytes for all ranks (/dev/shm full?): "
                     "messages instead\n",
                     bytes);
      }
      return nullptr;
    }
    return std::make_unique<PosixSharedMemory>(data, bytes);
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  int64_t bytes_received() const override { return received_; }

  void AllGather(const void* mine, size_t bytes, std::vector<char>& all,
                 std::vector<size_t>& sizes) override {
    const uint64_t my_size = bytes;
    std::vector<uint64_t> all_sizes(size_);
    Check(
        MPI_Allgather(&my_size, 1, MPI_UINT64_T, all_sizes.data(), 1, MPI_UINT64_T, MPI_COMM_WORLD),
        "MPI_Allgather of the message sizes");
    std::vector<int> counts(size_), offsets(size_);
    uint64_t total = 0;
    for (int r = 0; r < size_; ++r) {
      IM3HRL_DEMAND(
          all_sizes[r] < (uint64_t{1} << 31) && total + all_sizes[r] < (uint64_t{1} << 31),
          "a message of " << all_sizes[r] << " bytes from rank " << r
                          << " is beyond MPI's int counts");
      counts[r] = static_cast<int>(all_sizes[r]);
      offsets[r] = static_cast<int>(total);
      total += all_sizes[r];
    }
    all.resize(total);
    sizes.assign(all_sizes.begin(), all_sizes.end());
    Check(MPI_Allgatherv(mine, static_cast<int>(bytes), MPI_BYTE, all.data(), counts.data(),
                         offsets.data(), MPI_BYTE, MPI_COMM_WORLD),
          "MPI_Allgatherv");
    received_ += static_cast<int64_t>(total - bytes);
  }

  void AllGatherBlocks(void* data, const std::vector<size_t>& block_bytes) override {
    IM3HRL_DEMAND(static_cast<int>(block_bytes.size()) == size_, "one block per rank");
    std::vector<int> counts(size_), offsets(size_);
    uint64_t total = 0;
    for (int r = 0; r < size_; ++r) {
      IM3HRL_DEMAND(total + block_bytes[r] < (uint64_t{1} << 31),
                    "blocks of " << total + block_bytes[r] << " bytes are beyond MPI's int counts");
      counts[r] = static_cast<int>(block_bytes[r]);
      offsets[r] = static_cast<int>(total);
      total += block_bytes[r];
    }
    Check(MPI_Allgatherv(MPI_IN_PLACE, 0, MPI_DATATYPE_NULL, data, counts.data(), offsets.data(),
                         MPI_BYTE, MPI_COMM_WORLD),
          "MPI_Allgatherv in place");
    received_ += static_cast<int64_t>(total - block_bytes[rank_]);
  }

 private:
  // MPI counts are ints: a message of more than 1 GiB goes in pieces.
  template <typename F>
  static void InPieces(size_t bytes, F&& each) {
    constexpr size_t kPiece = size_t{1} << 30;
    for (size_t at = 0; at < bytes; at += kPiece) {
      each(at, static_cast<int>(std::min(kPiece, bytes - at)));
    }
  }

  int rank_ = 0, size_ = 1;
  MPI_Comm machine_ = MPI_COMM_NULL;  // this rank's machine
  MPI_Comm leaders_ = MPI_COMM_NULL;  // every machine's first rank (null on the others)
  int machine_rank_ = 0;
  bool contiguous_ = true;  // the machines are contiguous rank blocks
  int shared_ = 0;          // shared-memory objects made so far (this machine's names)
  int64_t received_ = 0;
};

}  // namespace

bool HaveMpi() { return true; }

std::string MpiLibrary() {
#ifdef OMPI_MAJOR_VERSION
  return "Open MPI " + std::to_string(OMPI_MAJOR_VERSION) + "." +
         std::to_string(OMPI_MINOR_VERSION) + "." + std::to_string(OMPI_RELEASE_VERSION);
#else
  return "MPI " + std::to_string(MPI_VERSION) + "." + std::to_string(MPI_SUBVERSION);
#endif
}

std::unique_ptr<Team> StartMpiTeam(int* argc, char*** argv, int ranks_per_machine) {
  int provided = 0;
  Check(MPI_Init_thread(argc, argv, MPI_THREAD_SERIALIZED, &provided), "MPI_Init_thread");
  if (provided < MPI_THREAD_SERIALIZED) {
    MPI_Finalize();
    throw InputError("this MPI cannot be called from a trial's thread (MPI_THREAD_SERIALIZED)");
  }
  return std::make_unique<MpiTeam>(ranks_per_machine);
}

}  // namespace im3hrl::engine
