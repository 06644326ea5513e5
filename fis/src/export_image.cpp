// Writes the compact program image (.tfp) that fis/runtime/terrafis_runtime.h loads; the layout
// is documented in fis/runtime/FORMAT.md (version kProgramImageVersion). Everything is
// little-endian and packed, so that the image reads the same on any target.
#include <cstring>

#include "export_internal.h"
#include "terrafis/fis/export.h"

namespace terrafis::fis {
namespace {

class ImageWriter {
 public:
  void U32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) bytes_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void I32(int v) { U32(static_cast<std::uint32_t>(v)); }
  void U64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) bytes_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void F64(double v) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    U64(bits);
  }
  void Bytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const std::uint8_t*>(data);
    bytes_.insert(bytes_.end(), p, p + n);
  }
  void PatchU32(std::size_t at, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) bytes_[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
  }
  std::vector<std::uint8_t>& bytes() { return bytes_; }

 private:
  std::vector<std::uint8_t> bytes_;
};

}  // namespace

ExportResult ExportProgramImage(const Model& model, const ExportOptions& options) {
  ExportResult result;
  detail::FlatProgram fp;
  if (!detail::Flatten(model, &fp, &result.diagnostics)) return result;
  if (fp.formula_stack > 64) {
    Diagnostic d;
    d.file = model.source_name;
    d.message = "a formula needs a stack of " + std::to_string(fp.formula_stack) +
                " values; the runtime evaluates formulas of at most 64";
    result.diagnostics.push_back(d);
    return result;
  }
  std::string names;
  for (const auto& io : fp.inputs) names += io.name + '\0';
  for (const auto& io : fp.outputs) names += io.name + '\0';

  ImageWriter w;
  w.Bytes("TFISPRG\x1a", 8);
  w.U32(kProgramImageVersion);
  w.U32(0);  // total size, patched below
  w.U64(Fnv1a64(options.source_text));
  w.U32(0);  // flags
  w.I32(static_cast<int>(fp.systems.size()));
  w.I32(static_cast<int>(fp.inputs.size()));
  w.I32(static_cast<int>(fp.outputs.size()));
  w.I32(fp.n_slots);
  w.I32(fp.n_acts);
  w.I32(fp.stack_size);
  w.I32(fp.formula_stack);
  w.I32(static_cast<int>(fp.params.size()));
  w.I32(static_cast<int>(fp.terms.size()));
  w.I32(static_cast<int>(fp.vars.size()));
  w.I32(static_cast<int>(fp.code.size()));
  w.I32(static_cast<int>(fp.rules.size()));
  w.I32(static_cast<int>(fp.blocks.size()));
  w.I32(static_cast<int>(names.size()));
  w.U32(0);  // reserved
  for (double p : fp.params) w.F64(p);
  for (const auto& t : fp.terms) {
    w.I32(t.type);
    w.I32(t.first_param);
    w.I32(t.n_params);
    w.I32(t.tsk);
    w.F64(t.height);
  }
  for (const auto& v : fp.vars) {
    w.F64(v.min);
    w.F64(v.max);
    w.F64(v.default_value);
    for (int x :
         {v.slot, v.clamp, v.first_term, v.n_terms, v.aggregation, v.defuzzifier, v.resolution,
          v.lock_previous, v.first_nan_dep, v.n_nan_deps, v.first_act, v.n_act})
      w.I32(x);
  }
  for (int c : fp.code) w.I32(c);
  for (const auto& r : fp.rules) {
    w.I32(r.antecedent);
    w.I32(r.first_consequent);
    w.I32(r.n_consequents);
    w.I32(0);
    w.F64(r.weight);
  }
  for (const auto& b : fp.blocks)
    for (int x : {b.conjunction, b.disjunction, b.implication, b.first_rule, b.n_rules}) w.I32(x);
  for (const auto& s : fp.systems)
    for (int x :
         {s.first_input, s.n_inputs, s.first_output, s.n_outputs, s.first_block, s.n_blocks})
      w.I32(x);
  for (const auto& io : fp.inputs) {
    w.F64(io.min);
    w.F64(io.max);
  }
  for (const auto& io : fp.outputs) {
    w.F64(io.min);
    w.F64(io.max);
  }
  w.Bytes(names.data(), names.size());
  const std::size_t total = w.bytes().size() + 8;
  w.PatchU32(12, static_cast<std::uint32_t>(total));
  w.U64(
      Fnv1a64(std::string_view(reinterpret_cast<const char*>(w.bytes().data()), w.bytes().size())));
  result.bytes = std::move(w.bytes());
  result.ok = true;
  return result;
}

}  // namespace terrafis::fis
