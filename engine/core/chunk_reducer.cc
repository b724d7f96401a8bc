#include "engine/core/chunk_reducer.h"

#include <algorithm>
#include <utility>

#include "engine/core/check.h"
#include "engine/core/parallel_for.h"

namespace im3hrl::engine {

// The arrays the team's ranks share, each on a 64-byte boundary (ranks writing neighbouring
// arrays do not share a cache line): every vector's chunks, every vector's sum, the chunks'
// scalars.
struct ChunkReducer::Shared {
  std::unique_ptr<SharedMemory> memory;
  int workers = 0;
  std::vector<float*> chunks, sums;
  double* scalars = nullptr;
};

ChunkReducer::ChunkReducer(std::vector<Eigen::Index> sizes, int scalars)
    : sizes_(std::move(sizes)), scalars_(scalars) {
  IM3HRL_DEMAND(sizes_.size() <= kMaxVectors, "at most " << kMaxVectors << " vectors a chunk");
}

ChunkReducer& ChunkReducer::operator=(const ChunkReducer& other) {
  if (this != &other) *this = ChunkReducer(other.sizes_, other.scalars_);
  return *this;
}

ChunkReducer::ChunkReducer(ChunkReducer&&) noexcept = default;
ChunkReducer& ChunkReducer::operator=(ChunkReducer&&) noexcept = default;
ChunkReducer::~ChunkReducer() = default;

bool ChunkReducer::SharedChunks(int workers, Team* team) {
  if (shared_ != nullptr && shared_->workers == workers) return shared_->memory != nullptr;
  auto padded = [](size_t bytes) { return (bytes + 63) / 64 * 64; };
  const size_t w = static_cast<size_t>(workers);
  std::vector<size_t> sizes;
  for (Eigen::Index s : sizes_) sizes.push_back(sizeof(float) * static_cast<size_t>(s) * w);
  for (Eigen::Index s : sizes_) sizes.push_back(sizeof(float) * static_cast<size_t>(s));
  sizes.push_back(sizeof(double) * static_cast<size_t>(scalars_) * w);
  std::vector<size_t> offsets;
  size_t bytes = 0;
  for (size_t size : sizes) {
    offsets.push_back(bytes);
    bytes += padded(size);
  }
  shared_ = std::make_unique<Shared>();
  shared_->workers = workers;
  shared_->memory = team->ShareMemory(bytes);  // every rank reduces here alike
  if (shared_->memory == nullptr) return false;
  char* base = shared_->memory->data();
  const size_t v = sizes_.size();
  for (size_t i = 0; i < v; ++i) {
    shared_->chunks.push_back(reinterpret_cast<float*>(base + offsets[i]));
    shared_->sums.push_back(reinterpret_cast<float*>(base + offsets[v + i]));
  }
  shared_->scalars = reinterpret_cast<double*>(base + offsets[2 * v]);
  return true;
}

// Elements [begin, end) of vector v's worker-order sum over chunks [columns.first,
// columns.last), on the threads; `columns.onto` adds them to what `out` holds (the sum of the
// chunks before them), else the first chunk is copied. Elementwise, so any slicing gives the
// additions of one thread.
void ChunkReducer::SumRange(int workers, int threads, int v, Eigen::Index begin, Eigen::Index end,
                            Columns columns, const float* chunks, float* out) const {
  const Eigen::Map<const Eigen::MatrixXf> all(chunks, sizes_[v], workers);
  ParallelFor(threads, threads, Spread::kStatic, [&](int t, int) {
    const Eigen::Index b = begin + (end - begin) * t / threads;
    const Eigen::Index count = begin + (end - begin) * (t + 1) / threads - b;
    Eigen::Map<Eigen::VectorXf> sum(out + b, count);
    int w = columns.first;
    if (!columns.onto && w < columns.last) sum = all.col(w++).segment(b, count);
    for (; w < columns.last; ++w) sum += all.col(w).segment(b, count);
  });
}

void ChunkReducer::Reduce(int workers, int threads, Team* team, Compute compute, Vector vector,
                          std::initializer_list<float*> sum_list) {
  IM3HRL_DEMAND(sum_list.size() == sizes_.size(), "a sum for each of the chunks' vectors");
  float* const* sums = sum_list.begin();
  threads = std::max(1, std::min(threads, workers));
  chunk_scalars_.resize(size_t(workers) * scalars_);  // each chunk's are set by compute
  std::fill(chunk_scalars_.begin(), chunk_scalars_.end(), 0.0);
  const bool shared = team != nullptr && team->size() > 1;
  if (!shared && threads == 1) {
    ReduceSerially(workers, compute, vector, sums);
    return;
  }
  // The chunks' vectors: in memory the team's ranks share (one machine), or in this process's
  // matrix (threads only, or ranks that exchange messages).
  const bool in_memory = shared && SharedChunks(workers, team);
  float* chunks[kMaxVectors];
  ChunkBuffers(workers, in_memory, chunks);
  // Part t computes its share of this process's chunks (all, or the team's block of this rank).
  const auto [first, last] = shared ? team->MyBlock(workers) : std::pair<int, int>{0, workers};
  const int parts = std::max(1, std::min(threads, last - first));
  ParallelFor(parts, parts, Spread::kStatic, [&](int t, int) {
    const int count = last - first;
    for (int w = first + t * count / parts; w < first + (t + 1) * count / parts; ++w) {
      compute(t, w, chunk_scalars_.data() + size_t(w) * scalars_);
      for (size_t v = 0; v < sizes_.size(); ++v) {
        Eigen::Map<Eigen::MatrixXf>(chunks[v], sizes_[v], workers).col(w) =
            Eigen::Map<const Eigen::VectorXf>(vector(t, static_cast<int>(v)), sizes_[v]);
      }
    }
  });
  if (in_memory) {
    SumInSharedMemory(workers, threads, team, first, last, chunks, sums);
    return;
  }
  if (shared) Exchange(workers, team, chunks);
  for (size_t v = 0; v < sizes_.size(); ++v) {
    SumRange(workers, threads, static_cast<int>(v), 0, sizes_[v], {0, workers, false}, chunks[v],
             sums[v]);
  }
}

// One thread, one process: each chunk added as it ends (the additions of the other paths).
void ChunkReducer::ReduceSerially(int workers, Compute compute, Vector vector, float* const* sums) {
  for (int w = 0; w < workers; ++w) {
    compute(0, w, chunk_scalars_.data() + size_t(w) * scalars_);
    for (size_t v = 0; v < sizes_.size(); ++v) {
      Eigen::Map<Eigen::VectorXf> sum(sums[v], sizes_[v]);
      const Eigen::Map<const Eigen::VectorXf> chunk(vector(0, static_cast<int>(v)), sizes_[v]);
      if (w == 0) {
        sum = chunk;
      } else {
        sum += chunk;
      }
    }
  }
}

void ChunkReducer::ChunkBuffers(int workers, bool in_memory, float** chunks) {
  if (in_memory) {
    std::copy(shared_->chunks.begin(), shared_->chunks.end(), chunks);
    return;
  }
  Eigen::Index floats = 0;
  for (Eigen::Index s : sizes_) floats += s;
  if (chunks_.size() < floats * workers) chunks_.resize(floats, workers);
  float* next = chunks_.data();
  for (size_t v = 0; v < sizes_.size(); ++v) {
    chunks[v] = next;
    next += sizes_[v] * workers;
  }
}

// Each rank sums its slice of every vector over its machine's chunks, in place, onto the sum of
// the chunks of the machines before it, which the previous machine's first rank receives; the
// last machine's first rank then sends the whole sum to the others'. So the additions are those
// of one process, in worker order, and a machine receives 2 vectors' worth of sums, not the other
// machines' chunks. One machine exchanges nothing: its ranks' chunk scalars go through the
// memory too, read before the last barrier, since the next reduction rewrites them after it.
void ChunkReducer::SumInSharedMemory(int workers, int threads, Team* team, int first, int last,
                                     float* const* chunks, float* const* sums) {
  const int machines = team->machines(), machine = team->machine();
  const auto [rank_first, rank_last] = team->MachineRanks(machine);
  const bool leader = team->rank() == rank_first;
  const int first_worker = team->Block(workers, rank_first).first;
  const Columns columns{first_worker, team->Block(workers, rank_last - 1).second, first_worker > 0};
  if (machines == 1) {
    std::copy(chunk_scalars_.begin() + size_t(first) * scalars_,
              chunk_scalars_.begin() + size_t(last) * scalars_,
              shared_->scalars + size_t(first) * scalars_);
  } else {
    ExchangeBlocks(workers, team, chunk_scalars_.data(), sizeof(double) * size_t(scalars_));
  }
  team->MachineBarrier();
  auto vector_bytes = [&](size_t v) { return sizeof(float) * static_cast<size_t>(sizes_[v]); };
  if (machines > 1) {
    for (size_t v = 0; v < sizes_.size() && leader && machine > 0; ++v) {
      team->ReceiveFromPreviousMachine(shared_->sums[v], vector_bytes(v));
    }
    team->MachineBarrier();
  }
  const int local = team->rank() - rank_first, ranks = rank_last - rank_first;
  int64_t slices = 0, rest = 0;
  for (size_t v = 0; v < sizes_.size(); ++v) {
    const Eigen::Index b = sizes_[v] * local / ranks, e = sizes_[v] * (local + 1) / ranks;
    SumRange(workers, threads, static_cast<int>(v), b, e, columns, chunks[v], shared_->sums[v]);
    slices += e - b;
    rest += sizes_[v] - (e - b);
  }
  if (machines == 1) {
    std::copy(shared_->scalars, shared_->scalars + size_t(workers) * scalars_,
              chunk_scalars_.begin());
  }
  team->MachineBarrier();
  if (machines > 1) {
    for (size_t v = 0; v < sizes_.size() && leader; ++v) {
      if (machine + 1 < machines) team->SendToNextMachine(shared_->sums[v], vector_bytes(v));
    }
    for (size_t v = 0; v < sizes_.size() && leader; ++v) {
      team->BroadcastFromLastMachine(shared_->sums[v], vector_bytes(v));
    }
    team->MachineBarrier();
  }
  for (size_t v = 0; v < sizes_.size(); ++v) {
    std::copy(shared_->sums[v], shared_->sums[v] + sizes_[v], sums[v]);
  }
  // Read of the machine's other ranks' writes: their chunks' part of this rank's slices, the rest
  // of the sums and (one machine) their chunks' scalars.
  const int64_t others = (columns.last - columns.first) - (last - first);
  team->CountSharedRead(
      static_cast<int64_t>(sizeof(float)) * (others * slices + rest) +
      (machines == 1 ? static_cast<int64_t>(sizeof(double)) * scalars_ * (workers - (last - first))
                     : 0));
}

// Rank blocks of `bytes_per_chunk` bytes a chunk, contiguous in rank order: gathered in place
// (the block sizes in a buffer kept from update to update).
void ChunkReducer::ExchangeBlocks(int workers, Team* team, void* data, size_t bytes_per_chunk) {
  block_bytes_.resize(size_t(team->size()));
  for (int rank = 0; rank < team->size(); ++rank) {
    const auto [a, b] = team->Block(workers, rank);
    block_bytes_[size_t(rank)] = bytes_per_chunk * static_cast<size_t>(b - a);
  }
  team->AllGatherBlocks(data, block_bytes_);
}

// The chunks' columns (and scalars) are contiguous, rank blocks in rank order: gathered in place.
void ChunkReducer::Exchange(int workers, Team* team, float* const* chunks) {
  for (size_t v = 0; v < sizes_.size(); ++v) {
    ExchangeBlocks(workers, team, chunks[v], sizeof(float) * static_cast<size_t>(sizes_[v]));
  }
  ExchangeBlocks(workers, team, chunk_scalars_.data(), sizeof(double) * size_t(scalars_));
}

}  // namespace im3hrl::engine
