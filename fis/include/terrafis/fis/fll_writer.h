// Export of a model to fuzzylite's FLL (the format fuzzylite 6 reads with FllImporter).
//
// FLL holds one engine: a model of one system, with fuzzylite's term types, norms, hedges and
// defuzzifiers. Refused: several systems, exact integral defuzzifiers (unless
// WriteOptions::exact_resolution), shoulders that fuzzylite cannot express, names fuzzylite would
// read as keywords, `not (…)` over a compound whose block norms are not De Morgan duals.
#pragma once

#include "terrafis/fis/formats.h"
#include "terrafis/fis/model.h"

namespace terrafis::fis {

WriteResult WriteFll(const Model& model, const WriteOptions& options = {});

}  // namespace terrafis::fis
