#include "engine/results/result_merge.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <sstream>
#include <utility>

#include "engine/core/check.h"
#include "engine/results/hdf5_util.h"
#include "engine/results/isolated.h"
#include "engine/results/output_lock.h"
#include "engine/results/result_reader.h"
#include "engine/results/result_writer.h"
#include "engine/spec/spec.h"

namespace im3hrl::engine {
namespace {

struct Input {
  std::string path;
  RunResults run;
  ExperimentSpec spec;
  std::string spec_base;  // the effective spec without its seeds and methods
  std::map<std::string, std::string> method_toml;  // name -> the spec of that method alone
};

std::string TrialName(const std::string& method, int64_t seed) {
  return method + "/seed_" + std::to_string(seed);
}

// "line N: `a` vs `b`" for the first line where two texts differ.
std::string FirstDifference(const std::string& a, const std::string& b) {
  std::istringstream sa(a), sb(b);
  std::string la, lb;
  for (int line = 1;; ++line) {
    const bool more_a = static_cast<bool>(std::getline(sa, la));
    const bool more_b = static_cast<bool>(std::getline(sb, lb));
    if (!more_a && !more_b) return "";
    if (!more_a) la = "(end)";
    if (!more_b) lb = "(end)";
    if (la != lb) return "line " + std::to_string(line) + ": `" + la + "` vs `" + lb + "`";
  }
}

std::string BaseName(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

Input ReadInput(const std::string& path, const Registry& registry) {
  Input input;
  input.path = path;
  input.run = ReadResultsIsolated(path);  // InputError names the file
  if (input.run.status != Status::kComplete) {
    throw InputError(path + ": status \"" + std::string(StatusName(input.run.status)) +
                     "\": only complete result files can be merged");
  }
  try {
    input.spec = ParseSpec(input.run.spec, path + " (its spec attribute)", {}, registry);
  } catch (const InputError& e) {
    throw InputError(
        path + ": its recorded spec does not parse with this build: " + std::string(e.what()));
  }
  ExperimentSpec base = input.spec;
  base.experiment.seeds.clear();
  base.methods.clear();
  input.spec_base = base.EffectiveToml();
  for (const MethodSpec& m : input.spec.methods) {
    base.methods = {m};
    input.method_toml[m.name] = base.EffectiveToml();
  }
  return input;
}

template <typename T>
bool Wanted(const std::vector<T>& wanted, const T& x) {
  return wanted.empty() || std::find(wanted.begin(), wanted.end(), x) != wanted.end();
}

std::string Name(const std::string& name) { return name; }
std::string Name(int64_t seed) { return std::to_string(seed); }

// `all` restricted to the `wanted` keys (empty: all): in `all`'s order, or in `wanted`'s when
// `given_order` (seeds: a run records them as given). A key given twice or held by no input is
// refused, naming it and what there is.
template <typename T, typename K, typename KeyOf>
std::vector<T> Kept(const std::vector<T>& all, const std::vector<K>& wanted,
                    const std::string& what, bool given_order, KeyOf key_of) {
  if (wanted.empty()) return all;
  const auto find = [&](const K& key) {
    return std::find_if(all.begin(), all.end(), [&](const T& x) { return key_of(x) == key; });
  };
  for (size_t i = 0; i < wanted.size(); ++i) {
    const std::string flag = "--" + what + " " + Name(wanted[i]);
    if (std::find(wanted.begin(), wanted.begin() + i, wanted[i]) != wanted.begin() + i) {
      throw InputError(flag + " is given twice");
    }
    if (find(wanted[i]) == all.end()) {
      std::string there;
      for (const T& x : all) there += (there.empty() ? "" : ", ") + Name(key_of(x));
      throw InputError(flag + ": no input holds that " + what + " (they hold " + there + ")");
    }
  }
  std::vector<T> kept;
  if (given_order) {
    for (const K& key : wanted) kept.push_back(*find(key));
  } else {
    for (const T& x : all) {
      if (Wanted(wanted, key_of(x))) kept.push_back(x);
    }
  }
  return kept;
}

}  // namespace

namespace {

// What a merge will write: the inputs, the merged spec, and which input holds each kept trial.
struct MergePlan {
  std::vector<Input> files;
  ExperimentSpec merged;
  std::vector<Trial> trials;
  std::map<std::pair<std::string, int64_t>, size_t> source;
  bool mixed_builds = false;
};

// Input i against the first and the earlier ones: the same spec but for seeds and methods, the
// same definition of each method, the same build unless --any-build, no trial twice.
void AddInput(size_t i, const MergeOptions& options, MergePlan& plan,
              std::vector<MethodSpec>& methods, std::map<std::string, size_t>& method_first,
              std::vector<int64_t>& seeds) {
  const Input& first = plan.files.front();
  const Input& f = plan.files[i];
  if (f.spec_base != first.spec_base) {
    throw InputError(f.path + " and " + first.path +
                     " are runs of different specs (seeds and methods aside), first difference "
                     "at " +
                     FirstDifference(first.spec_base, f.spec_base));
  }
  for (const MethodSpec& m : f.spec.methods) {
    const auto [it, inserted] = method_first.emplace(m.name, i);
    if (inserted) {
      methods.push_back(m);
      continue;
    }
    const Input& earlier = plan.files[it->second];
    const std::string& a = earlier.method_toml.at(m.name);
    const std::string& b = f.method_toml.at(m.name);
    if (a != b) {
      throw InputError("method \"" + m.name + "\" differs between " + earlier.path + " and " +
                       f.path + ", first difference at " + FirstDifference(a, b));
    }
  }
  if (f.run.build != first.run.build) {
    plan.mixed_builds = true;
    if (!options.any_build) {
      throw InputError(f.path + " was written by " + f.run.build + ", " + first.path + " by " +
                       first.run.build +
                       "; merging the results of different builds needs --any-build (each "
                       "trial then records its build)");
    }
  }
  for (int64_t seed : f.spec.experiment.seeds) {
    if (std::find(seeds.begin(), seeds.end(), seed) == seeds.end()) seeds.push_back(seed);
  }
  for (const TrialResults& t : f.run.trials) {
    if (!Wanted(options.methods, t.method) || !Wanted(options.seeds, t.seed)) continue;
    const auto [it, inserted] = plan.source.emplace(std::make_pair(t.method, t.seed), i);
    if (!inserted) {
      throw InputError("trial " + TrialName(t.method, t.seed) + " is in both " +
                       plan.files[it->second].path + " and " + f.path +
                       "; inputs must not overlap");
    }
  }
}

// Every trial of the merged spec must come from some input, and nothing else.
void CheckComplete(const MergePlan& plan) {
  std::vector<std::string> missing;
  for (const Trial& t : plan.trials) {
    if (plan.source.count({plan.merged.methods[t.method].name, t.seed}) == 0) {
      missing.push_back(TrialName(plan.merged.methods[t.method].name, t.seed));
    }
  }
  if (!missing.empty()) {
    std::string list;
    for (size_t i = 0; i < missing.size() && i < 8; ++i) list += (i ? ", " : "") + missing[i];
    if (missing.size() > 8) list += ", ...";
    throw InputError("the inputs lack " + std::to_string(missing.size()) + " of the " +
                     std::to_string(plan.trials.size()) + " trials of the merged spec (" + list +
                     "): a shard, a seed or a method is missing");
  }
  if (plan.source.size() != plan.trials.size()) {
    throw InputError("the inputs hold trials outside their own specs (malformed files)");
  }
}

MergePlan PlanMerge(const std::vector<std::string>& inputs, const MergeOptions& options,
                    const Registry& registry) {
  const bool selecting = !options.methods.empty() || !options.seeds.empty();
  if (inputs.empty() || (inputs.size() < 2 && !selecting)) {
    throw InputError("merge needs at least two result files (or --method / --seed to keep)");
  }
  MergePlan plan;
  for (const std::string& path : inputs) plan.files.push_back(ReadInput(path, registry));
  std::vector<int64_t> seeds;
  std::vector<MethodSpec> methods;             // the union, in order of first appearance
  std::map<std::string, size_t> method_first;  // the first input naming each method
  for (size_t i = 0; i < plan.files.size(); ++i) {
    AddInput(i, options, plan, methods, method_first, seeds);
  }
  methods =
      Kept(methods, options.methods, "method", false, [](const MethodSpec& m) { return m.name; });
  seeds = Kept(seeds, options.seeds, "seed", true, [](int64_t seed) { return seed; });
  // An input that gives no kept trial would still set the root's attributes and builds.
  for (const Input& f : plan.files) {
    if (std::none_of(f.run.trials.begin(), f.run.trials.end(), [&](const TrialResults& t) {
          return Wanted(options.methods, t.method) && Wanted(options.seeds, t.seed);
        })) {
      throw InputError(f.path + " holds none of the kept trials: leave it out");
    }
  }
  plan.merged = plan.files.front().spec;
  plan.merged.experiment.seeds = seeds;
  plan.merged.methods = methods;
  plan.trials = ExpandTrials(plan.merged);
  CheckComplete(plan);
  return plan;
}

// The root: the first input's attributes and modules, then what makes it a merge.
void WriteMergedRoot(const MergePlan& plan, const MergeOptions& options, hid_t first_file,
                     hid_t root) {
  const Input& first = plan.files.front();
  std::string merged_from, started = first.run.started, finished = first.run.finished;
  for (const Input& f : plan.files) {
    merged_from += f.path + " (" + std::to_string(f.run.trials.size()) + " trials, " + f.run.build +
                   (f.run.shard.empty() ? "" : ", shard " + f.run.shard) + ")\n";
    started = std::min(started, f.run.started);
    finished = std::max(finished, f.run.finished);
  }
  {
    h5::Hid first_root = h5::OpenGroup(first_file, "/");
    h5::CopyAttributes(first_root.get(), root, first.path);
    h5::Check(H5Ocopy(first_file, "modules", root, "modules", H5P_DEFAULT, H5P_DEFAULT),
              "copy modules of " + first.path);
  }
  if (H5Aexists(root, "shard") > 0) h5::Check(H5Adelete(root, "shard"), "delete shard");
  h5::WriteAttribute(root, "spec", plan.merged.EffectiveToml());
  h5::WriteAttribute(root, "command_line", options.command_line);
  h5::WriteAttribute(root, "merged_from", merged_from);
  h5::WriteAttribute(root, "merged", UtcNow());
  h5::WriteAttribute(root, "started", started);
  h5::WriteAttribute(root, "finished", finished);
  if (plan.mixed_builds) {
    for (const char* key : {"build", "git_commit", "git_state"}) {
      h5::WriteAttribute(root, key, std::string("mixed: see each trial's source_build"));
    }
  }
}

// Each method's group from the input of its first kept seed, each trial from its own input.
void CopyMergedTrials(const MergePlan& plan, const std::vector<h5::Hid>& sources, hid_t root) {
  h5::Hid trials_group = h5::CreateGroup(root, "trials");
  for (const MethodSpec& method : plan.merged.methods) {
    const std::string method_path = "trials/" + method.name;
    const size_t method_source =
        plan.source.at({method.name, plan.merged.experiment.seeds.front()});
    h5::Hid from_method = h5::OpenGroup(sources[method_source].get(), method_path);
    h5::Hid to_method = h5::CreateGroup(trials_group.get(), method.name);
    h5::CopyAttributes(from_method.get(), to_method.get(), plan.files[method_source].path);
    h5::Check(
        H5Ocopy(from_method.get(), "modules", to_method.get(), "modules", H5P_DEFAULT, H5P_DEFAULT),
        "copy " + method_path + "/modules");
    for (int64_t seed : plan.merged.experiment.seeds) {
      const size_t i = plan.source.at({method.name, seed});
      const Input& f = plan.files[i];
      const std::string name = "seed_" + std::to_string(seed);
      h5::Hid from = h5::OpenGroup(sources[i].get(), method_path);
      // Not H5Ocopy: a trial merged before holds 9 attributes (h5::CopyTree says why).
      h5::CopyTree(from.get(), name, to_method.get(), method_path + "/" + name + " of " + f.path);
      h5::Hid copied = h5::OpenGroup(to_method.get(), name);
      // A trial merged before keeps the file and build it was run in.
      if (H5Aexists(copied.get(), "source_file") <= 0) {
        h5::WriteAttribute(copied.get(), "source_file", BaseName(f.path));
        h5::WriteAttribute(copied.get(), "source_build", f.run.build);
        h5::WriteAttribute(copied.get(), "source_git_commit", f.run.git_commit);
      }
    }
  }
}

void WriteMerged(const MergePlan& plan, const MergeOptions& options, const std::string& part) {
  h5::SilenceErrorStack();
  std::vector<h5::Hid> sources;
  for (const Input& f : plan.files) {
    sources.emplace_back(H5Fopen(f.path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    h5::Check(sources.back().get(), "open " + f.path);
  }
  h5::Hid fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  h5::Check(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_LATEST, H5F_LIBVER_LATEST), "libver");
  h5::Hid target(H5Fcreate(part.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose);
  h5::Check(target.get(), "create " + part);
  WriteMergedRoot(plan, options, sources[0].get(), target.get());
  CopyMergedTrials(plan, sources, target.get());
  h5::Check(H5Fflush(target.get(), H5F_SCOPE_GLOBAL), "flush " + part);
  if (!target.Close()) throw std::runtime_error("HDF5 error: close " + part + h5::LastOsReason());
  ReadResults(part);  // what a reader will find: it opens read-only and reads whole
}

}  // namespace

MergeSummary MergeResults(const std::vector<std::string>& inputs, const std::string& out,
                          const MergeOptions& options, const Registry& registry) {
  const MergePlan plan = PlanMerge(inputs, options, registry);
  const OutputLock lock(out);
  const std::string part = PartPath(out);
  if (access(part.c_str(), F_OK) == 0) {
    // A killed run's (or merge's) unfinished file: its trials may be all that is left of it.
    throw InputError(part +
                     " exists (the file of an unfinished run?): move it away or merge "
                     "to another --out");
  }
  // In a forked child: libhdf5 1.10 can crash when the disk fills during an object copy.
  const IsolatedOutcome written = RunIsolated([&] { WriteMerged(plan, options, part); });
  if (!written.ok) {
    std::remove(part.c_str());
    if (written.input_error) throw InputError(written.error);
    throw std::runtime_error("cannot write " + part + ": " + written.error);
  }
  try {
    DurableRename(part, out);
  } catch (const std::runtime_error&) {
    std::remove(part.c_str());
    throw;
  }
  MergeSummary summary;
  summary.mixed_builds = plan.mixed_builds;
  summary.trials = static_cast<int>(plan.trials.size());
  summary.methods = static_cast<int>(plan.merged.methods.size());
  summary.seeds = plan.merged.experiment.seeds;
  return summary;
}

}  // namespace im3hrl::engine
