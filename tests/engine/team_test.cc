// engine/core/team.h without MPI: the blocks ranks own, and the byte stream they exchange.
#include "engine/core/team.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace im3hrl::engine {
namespace {

// A team whose ranks are only numbers (Block needs no exchange).
class Numbers final : public Team {
 public:
  Numbers(int rank, int size, std::vector<int> machine_starts = {}) : rank_(rank), size_(size) {
    if (!machine_starts.empty()) set_machine_starts(std::move(machine_starts));
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void AllGather(const void*, size_t, std::vector<char>&, std::vector<size_t>&) override {}
  void AllGatherBlocks(void*, const std::vector<size_t>&) override {}
  int64_t bytes_received() const override { return 0; }
  void Barrier() override {}

 private:
  int rank_, size_;
};

// The ranks' blocks tile [0, count) in rank order, none more than one item larger than another.
TEST(TeamTest, BlocksTileTheItemsInRankOrder) {
  for (const int size : {1, 2, 3, 5, 19}) {
    for (const int count : {0, 1, 2, 19, 38, 100}) {
      int next = 0, smallest = count, largest = 0;
      for (int r = 0; r < size; ++r) {
        const auto [first, last] = Numbers(r, size).MyBlock(count);
        EXPECT_EQ(first, next) << count << " over " << size;
        next = last;
        smallest = std::min(smallest, last - first);
        largest = std::max(largest, last - first);
      }
      EXPECT_EQ(next, count);
      EXPECT_LE(largest - smallest, 1);
    }
  }
}

// Machines are contiguous rank blocks: each rank finds the one its rank falls in; a team that
// names none is one machine, which never exchanges with another.
TEST(TeamTest, EachRankIsOnTheMachineWhoseRanksHoldIt) {
  const std::vector<int> starts = {0, 3, 4, 6};  // ranks 0-2, 3, 4-5
  const int expected[] = {0, 0, 0, 1, 2, 2};
  for (int r = 0; r < 6; ++r) {
    const Numbers team(r, 6, starts);
    EXPECT_EQ(team.machines(), 3);
    EXPECT_EQ(team.machine(), expected[r]) << "rank " << r;
    const auto [first, last] = team.MachineRanks(team.machine());
    EXPECT_LE(first, r);
    EXPECT_LT(r, last);
  }
  Numbers one(2, 5);
  EXPECT_EQ(one.machines(), 1);
  EXPECT_EQ(one.machine(), 0);
  EXPECT_EQ(one.MachineRanks(0), std::make_pair(0, 5));
  float x = 0;
  EXPECT_THROW(one.SendToNextMachine(&x, sizeof(x)), std::logic_error);
  EXPECT_THROW(one.BroadcastFromLastMachine(&x, sizeof(x)), std::logic_error);
}

TEST(TeamTest, BytesComeBackInTheOrderWrittenAndReadingPastTheEndThrows) {
  std::vector<char> bytes;
  ByteWriter writer(bytes);
  writer.Put<int64_t>(-7);
  writer.Put<uint8_t>(1);
  writer.PutString("rank 1 failed");
  writer.PutFloats(std::vector<float>{1.5f, -2.0f, 3.25f});
  ByteReader reader(bytes.data(), bytes.size());
  EXPECT_EQ(reader.Get<int64_t>(), -7);
  EXPECT_EQ(reader.Get<uint8_t>(), 1);
  EXPECT_EQ(reader.GetString(), "rank 1 failed");
  std::vector<float> floats;
  reader.GetFloats(floats);
  EXPECT_EQ(floats, (std::vector<float>{1.5f, -2.0f, 3.25f}));
  EXPECT_THROW(reader.Get<uint8_t>(), std::runtime_error);
  // A count that promises more than the message holds is refused, not read beyond it.
  std::vector<char> short_message;
  ByteWriter(short_message).Put<uint64_t>(1000);
  ByteReader truncated(short_message.data(), short_message.size());
  EXPECT_THROW(truncated.GetFloats(floats), std::runtime_error);
}

}  // namespace
}  // namespace im3hrl::engine
