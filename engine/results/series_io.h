// engine/results/series_io.h — a trial's series (engine/results/result_schema.h) as whole
// datasets: read by the result reader and the checkpoint reader, written by the checkpoint, so
// that a result file and a checkpoint hold a trial's rows at the schema's paths, in its types
// and shapes (the result writer grows the same datasets a row at a time).
#pragma once

#include <hdf5.h>

#include <cstddef>
#include <string>
#include <vector>

#include "engine/results/hdf5_util.h"
#include "engine/results/result_schema.h"

namespace im3hrl::engine {

// Every component of `path` under `parent` is a hard link, else InputError naming `full`: the
// engine writes nothing else, and an external link would make a reader open whatever file a
// crafted file names. Absent components are left to the caller's "missing" check.
void RequireHardLinks(hid_t parent, const std::string& path, const std::string& full);

// A numeric dataset of the expected type class and rank (and column count, for rank 2), as
// doubles; anything else throws InputError naming the dataset (`group_path` + `name`).
std::vector<double> ReadShaped(hid_t parent, const std::string& group_path, const std::string& name,
                               H5T_class_t type_class, int rank, size_t cols);

// The HDF5 element type a series of `type` is stored in.
h5::ElementType ElementTypeOf(SeriesType type);

// Series `series` of the trial group `trial`, its type class and shape checked (`modules`
// columns for a per-module series); `group_path` names the group in messages.
std::vector<double> ReadSeries(hid_t trial, const std::string& group_path, TrialSeries series,
                               size_t modules);

// Writes series `series` into `trial` (its group created if missing): `values` row-major,
// `modules` per row for a per-module series.
void WriteSeries(hid_t trial, TrialSeries series, const std::vector<double>& values, int modules);

}  // namespace im3hrl::engine
