// engine/spec/spec_diff.h — what differs between two effective specs (ExperimentSpec::
// EffectiveToml), for messages that refuse a file written from another one: the first keys
// whose values differ, with both values.
#pragma once

#include <string>

namespace im3hrl::engine {

// "" if the two specs hold the same keys and values; else, e.g.,
// "method CURIOUS: schedule.epochs is 6 there, 7 here (and 1 more difference)". `there` is
// the spec the file was written from, `here` this run's. At most `shown` keys are named.
std::string DescribeSpecDifference(const std::string& there, const std::string& here,
                                   int shown = 3);

}  // namespace im3hrl::engine
