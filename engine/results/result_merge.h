// engine/results/result_merge.h — joins complete result files of one study into one (`im3hrl
// merge`): the shards of a `run --shard i/n` sweep, runs of one spec with different seeds (a study
// extended by more seeds later) or with different methods (`run --method`, a method added later).
// The inputs must be complete, of this format version, runs of the same effective spec apart from
// their seed lists and method lists (a method in several inputs must be the same there), by one
// build (unless any_build), and hold no trial twice; together they must hold every trial of the
// merged spec (the union of the inputs' methods, in order of first appearance, × the union of their
// seeds), which the output records as its spec: a merge of all shards has the spec of the
// unsharded run. Trials are copied unchanged in the merged spec's trial order, each gaining
// source_file / source_build / source_git_commit attributes (kept if it has them); the root's
// attributes are the first input's, with merged_from listing every input. Written as OUT.part and
// renamed, so OUT is complete or absent. With `methods` or `seeds` only those trials are kept (from
// one input or several): a file split by method or seed, each part the file a run of that subset
// writes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace im3hrl::engine {

class Registry;

struct MergeOptions {
  bool any_build = false;  // accept inputs written by different builds (recorded per trial)
  // Keep only these methods / seeds (empty: all); each must be in some input.
  std::vector<std::string> methods;
  std::vector<int64_t> seeds;
  std::string command_line;
};

struct MergeSummary {
  int trials = 0;
  int methods = 0;
  std::vector<int64_t> seeds;  // of the merged spec, in order
  bool mixed_builds = false;
};

// Throws InputError naming the input and the reason for anything it refuses; nothing is left
// at `out` then (an earlier file there is only replaced by a successful merge).
MergeSummary MergeResults(const std::vector<std::string>& inputs, const std::string& out,
                          const MergeOptions& options, const Registry& registry);

}  // namespace im3hrl::engine
