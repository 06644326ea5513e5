// Export of a model to fuzzylite's FLL, in the layout fuzzylite 6's FllExporter writes, with
// numbers written so that they read back exactly.
#include "terrafis/fis/fll_writer.h"

#include "formats_internal.h"

namespace terrafis::fis {
namespace {

using detail::FormatDouble;

std::string OneLine(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return text;
}

bool WriteTerms(const System& system, const Variable& variable, bool output, std::string* out,
                std::string* why) {
  for (const Term& term : variable.terms) {
    detail::FuzzyliteTerm fl;
    std::string term_why;
    if (!detail::ToFuzzyliteTerm(term, &fl, &term_why)) {
      *why = detail::Where(system, variable, output) + ": " + term_why;
      return false;
    }
    *out += "  term: " + term.name + ' ' + detail::FuzzyliteClass(fl.type);
    const std::string params = detail::FuzzyliteParameters(fl);
    if (!params.empty()) *out += ' ' + params;
    *out += '\n';
  }
  return true;
}

}  // namespace

WriteResult WriteFll(const Model& model, const WriteOptions& options) {
  WriteResult result;
  if (std::string why; !options.IsValid(&why)) {
    result.error = why;
    return result;
  }
  if (model.systems.size() != 1) {
    result.error = "an FLL file holds one engine, but the model has " +
                   std::to_string(model.systems.size()) +
                   " systems (write each system to its own file)";
    return result;
  }
  const System& system = model.systems.front();
  if (!detail::CheckNames(system, &result.error)) return result;

  std::string out = "Engine: " + system.name + '\n';
  if (!system.description.empty()) out += "description: " + OneLine(system.description) + '\n';

  for (const Variable& input : system.inputs) {
    out += "InputVariable: " + input.name + '\n';
    if (!input.description.empty()) out += "  description: " + OneLine(input.description) + '\n';
    out += std::string("  enabled: ") + (input.enabled ? "true" : "false") + '\n';
    out += "  range: " + FormatDouble(input.min) + ' ' + FormatDouble(input.max) + '\n';
    out += std::string("  lock-range: ") + (input.clamp ? "true" : "false") + '\n';
    if (!WriteTerms(system, input, false, &out, &result.error)) return result;
  }

  for (const Variable& output : system.outputs) {
    out += "OutputVariable: " + output.name + '\n';
    if (!output.description.empty()) out += "  description: " + OneLine(output.description) + '\n';
    out += std::string("  enabled: ") + (output.enabled ? "true" : "false") + '\n';
    out += "  range: " + FormatDouble(output.min) + ' ' + FormatDouble(output.max) + '\n';
    out += std::string("  lock-range: ") + (output.clamp ? "true" : "false") + '\n';
    out += std::string("  aggregation: ") + detail::FuzzyliteName(output.aggregation) + '\n';
    out += std::string("  defuzzifier: ") + detail::FuzzyliteName(output.defuzzifier.type) + ' ';
    if (detail::IsIntegral(output.defuzzifier.type)) {
      const int resolution = detail::WrittenResolution(system, output, options, &result.error);
      if (resolution == 0) return result;
      out += std::to_string(resolution);
    } else {
      out += detail::FuzzyliteName(output.defuzzifier.weighted);
    }
    out += '\n';
    out += "  default: " + FormatDouble(output.default_value) + '\n';
    out += std::string("  lock-previous: ") + (output.lock_previous ? "true" : "false") + '\n';
    if (!WriteTerms(system, output, true, &out, &result.error)) return result;
  }

  for (const RuleBlock& block : system.blocks) {
    out += "RuleBlock: " + block.name + '\n';
    if (!block.description.empty()) out += "  description: " + OneLine(block.description) + '\n';
    out += std::string("  enabled: ") + (block.enabled ? "true" : "false") + '\n';
    out += std::string("  conjunction: ") + detail::FuzzyliteName(block.conjunction) + '\n';
    out += std::string("  disjunction: ") + detail::FuzzyliteName(block.disjunction) + '\n';
    out += std::string("  implication: ") + detail::FuzzyliteName(block.implication) + '\n';
    out += "  activation: General\n";
    for (const Rule& rule : block.rules) {
      std::string text, why;
      if (!detail::FormatFuzzyliteRule(system, block, rule, &text, &why)) {
        result.error = detail::Where(system) + ", rule block '" + block.name + "': " + why;
        return result;
      }
      out += "  rule: " + text + '\n';
    }
  }
  result.ok = true;
  result.text = std::move(out);
  return result;
}

}  // namespace terrafis::fis
