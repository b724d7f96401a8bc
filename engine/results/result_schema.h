// engine/results/result_schema.h — the series of a result file's trial group, listed once: the
// writer creates them from this table (in its order), the reader checks shapes against it, a
// checkpoint holds its rows in them (engine/results/series_io.h), and
// `im3hrl schema` prints it as JSON — the description analysis/ reads (analysis/
// result_schema.json, which a test keeps equal to that output). A per-module series has one
// column per module (rows × modules); the others are 1-D. Besides these, train/ holds one
// float32 series per metric the agent names (Agent::TrainMetricNames).
#pragma once

#include <cstddef>
#include <string>

namespace im3hrl::engine {

enum class SeriesType { kInt64, kInt32, kFloat32 };

struct SeriesSpec {
  const char* group;  // "eval", "curriculum", "train"
  const char* name;
  SeriesType type;
  bool per_module;
  const char* meaning;
};

// Indexes into kTrialSeries, in its order.
enum TrialSeries {
  kEvalEpisode,
  kEvalEpoch,
  kEvalEnvSteps,
  kEvalSuccess,
  kEvalEpisodes,
  kEvalSuccessAchievable,
  kCurriculumEpisode,
  kCurriculumC,
  kCurriculumLp,
  kCurriculumP,
  kTrainEpisode,
  kTrialSeriesCount
};

inline constexpr SeriesSpec kTrialSeries[kTrialSeriesCount] = {
    {"eval", "episode", SeriesType::kInt64, false, "training episodes done when it was taken"},
    {"eval", "epoch", SeriesType::kInt32, false, "the epoch it ends (-1: before training)"},
    {"eval", "env_steps", SeriesType::kInt64, false, "training env steps done"},
    {"eval", "success", SeriesType::kFloat32, true, "test success per module"},
    {"eval", "episodes", SeriesType::kInt32, true, "test episodes per module"},
    {"eval", "success_achievable", SeriesType::kFloat32, false,
     "mean test success over the achievable modules"},
    {"curriculum", "episode", SeriesType::kInt64, false, "training episodes done"},
    {"curriculum", "C", SeriesType::kFloat32, true, "competence per module"},
    {"curriculum", "LP", SeriesType::kFloat32, true, "learning progress per module"},
    {"curriculum", "p", SeriesType::kFloat32, true, "selection probability per module"},
    {"train", "episode", SeriesType::kInt64, false, "training episodes done"},
};

// "eval/success".
inline std::string SeriesPath(const SeriesSpec& s) { return std::string(s.group) + "/" + s.name; }
const char* SeriesTypeName(SeriesType type);  // "int64", "int32", "float32"

// The table as JSON (with the file's format name and version), one series per line.
std::string ResultSchemaJson();

}  // namespace im3hrl::engine
