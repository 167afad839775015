// The arithmetic of shfarm, apart from Slurm: how a frame's rows are cut
// into strips of equal estimated cost, how a set of task costs finishes on
// N nodes (the makespan Slurm's in-order dispatch of an array gives), and
// how the strips' images are put back together into the whole frame.
#pragma once

#include <string>
#include <vector>

#include "util/error.h"

namespace shl::farm {

// Row boundaries y[0] = 0 < y[1] < ... < y[tiles] = rows.size(): strips whose
// summed costs are as equal as whole rows allow (each boundary at the row
// where the running cost first reaches k/tiles of the total; never an empty
// strip). Costs must be finite and non-negative; all-zero costs cut equal
// heights. tiles is clamped to 1..rows.
std::vector<int> BalancedRows(const std::vector<double>& rowCost, int tiles);

// The per-row cost a finished strip render implies: each strip's measured
// seconds spread evenly over its rows (the finest the measurement resolves).
// bounds as BalancedRows returns; seconds one per strip.
Expected<std::vector<double>> RowCostFromStrips(const std::vector<int>& bounds, const std::vector<double>& seconds);

// Wall time of running tasks of the given costs on `slots` parallel slots
// when each task starts, in index order, on the first slot to become free
// (how Slurm dispatches the tasks of one array on idle nodes), plus a fixed
// per-task overhead (scheduling, process start, reading the scene).
double Makespan(const std::vector<double>& taskCost, int slots, double perTaskOverhead = 0);

// Costs of `tiles` strips cut at bounds from the per-row costs.
std::vector<double> StripCosts(const std::vector<double>& rowCost, const std::vector<int>& bounds);

// Stacks the strip images tileFiles[k] (rows bounds[k]..bounds[k+1], each
// as wide as the frame) into output, written as the renderer writes a
// display: the same channels, channel names and sample type (8/16-bit
// integers stay integers, float stays float), atomically (temporary beside
// output, then rename). Fails naming the strip whose size or channels do not
// fit, before writing anything.
Status MergeStrips(const std::vector<std::string>& tileFiles, const std::vector<int>& bounds, const std::string& output);

}  // namespace shl::farm
