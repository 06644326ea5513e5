// MATLAB/Octave Fuzzy Logic Toolbox `.fis` files, read and written with fuzzylite 6's mapping
// (FisImporter/FisExporter): MATLAB's membership functions plus fuzzylite's own (`rampmf`,
// `cosinemf`, …), rule lines `in… , out… (weight) : connector` with hedges coded in the fraction
// of a term index, fuzzylite's extra keys `Default`, `LockPrevious`, `LockRange`, `Enabled`.
//
// The format has one set of methods for the whole system and no sample count: a reader gives
// every integral defuzzifier fuzzylite's default of 100 samples, and the writer refuses what the
// format cannot hold (several systems, per-output defuzzifiers or aggregations, per-block norms,
// resolutions other than 100, term heights, chained outputs in antecedents, nested or mixed
// and/or, hedge combinations without a code, locked input ranges).
#pragma once

#include <string>
#include <string_view>

#include "terrafis/fis/formats.h"
#include "terrafis/fis/model.h"

namespace terrafis::fis {

ImportResult ReadFis(std::string_view text, std::string name);
WriteResult WriteFis(const Model& model, const WriteOptions& options = {});

}  // namespace terrafis::fis
