// MPI's world as a Team (built only when CMake finds MPI; engine/no_mpi_team.cc otherwise).
#include <mpi.h>

#include <memory>
#include <stdexcept>
#include <string>

#include "engine/check.h"
#include "engine/team.h"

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

class MpiTeam final : public Team {
 public:
  MpiTeam() {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    // Errors come back as codes (Check throws), rather than aborting the job silently.
    MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  }
  ~MpiTeam() override { MPI_Finalize(); }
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
  int rank_ = 0, size_ = 1;
  int64_t received_ = 0;
};

}  // namespace

bool HaveMpi() { return true; }

std::unique_ptr<Team> StartMpiTeam(int* argc, char*** argv) {
  int provided = 0;
  Check(MPI_Init_thread(argc, argv, MPI_THREAD_SERIALIZED, &provided), "MPI_Init_thread");
  if (provided < MPI_THREAD_SERIALIZED) {
    MPI_Finalize();
    throw InputError("this MPI cannot be called from a trial's thread (MPI_THREAD_SERIALIZED)");
  }
  return std::make_unique<MpiTeam>();
}

}  // namespace im3hrl::engine
