#include "engine/results/result_schema.h"

#include "engine/results/result_writer.h"

namespace im3hrl::engine {

const char* SeriesTypeName(SeriesType type) {
  switch (type) {
    case SeriesType::kInt64:
      return "int64";
    case SeriesType::kInt32:
      return "int32";
    case SeriesType::kFloat32:
      break;
  }
  return "float32";
}

std::string ResultSchemaJson() {
  std::string json = "{\n  \"format\": \"" + std::string(kResultFormat) +
                     "\",\n  \"format_version\": " + std::to_string(kResultFormatVersion) +
                     ",\n  \"trial_series\": [\n";
  for (int i = 0; i < kTrialSeriesCount; ++i) {
    const SeriesSpec& s = kTrialSeries[i];
    json += "    {\"path\": \"" + SeriesPath(s) + "\", \"type\": \"" + SeriesTypeName(s.type) +
            "\", \"per_module\": " + (s.per_module ? "true" : "false") + ", \"meaning\": \"" +
            s.meaning + "\"}" + (i + 1 < kTrialSeriesCount ? "," : "") + "\n";
  }
  json +=
      "  ],\n  \"train_metrics\": {\"group\": \"train\", \"type\": \"float32\", "
      "\"per_module\": false}\n}\n";
  return json;
}

}  // namespace im3hrl::engine
