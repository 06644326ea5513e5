// IEC 61131-7 Fuzzy Control Language (`.fcl`), read and written with fuzzylite 6's mapping
// (FclImporter/FclExporter): FUNCTION_BLOCK, VAR_INPUT/VAR_OUTPUT, FUZZIFY/DEFUZZIFY with
// `RANGE := (min .. max)`, terms as IEC points `(x, y) …`, singletons or fuzzylite class names
// (`Triangle 0 1 2`), `METHOD : COG`, `ACCU : MAX`, `DEFAULT := v | NC`, `LOCK : PREVIOUS|RANGE`,
// RULEBLOCK with `AND`/`OR`/`ACT` and `RULE n : if … then … with w;`.
//
// The reader also takes the standard's spellings (keywords in any case, `(* … *)` comments, `ACCU`
// in a RULEBLOCK, `,` between conclusions). FCL has no sample count: a reader gives integral
// defuzzifiers fuzzylite's default of 100 samples; the writer refuses other resolutions, several
// systems, locked input ranges and `not (…)` over compounds whose norms are not De Morgan duals.
#pragma once

#include <string>
#include <string_view>

#include "terrafis/fis/formats.h"
#include "terrafis/fis/model.h"

namespace terrafis::fis {

ImportResult ReadFcl(std::string_view text, std::string name);
WriteResult WriteFcl(const Model& model, const WriteOptions& options = {});

}  // namespace terrafis::fis
