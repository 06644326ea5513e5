// Writes the generated C99 / C++17 header: the evaluator core (export_core.tfx) with only the
// sections the model needs, the model's flat tables as constants, and a documented entry point.
#include <cctype>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <vector>

#include "export_internal.h"
#include "terrafis/fis/export.h"
#include "terrafis/fis/term_types.h"

namespace terrafis::fis {
namespace detail {

namespace {

std::string Upper(std::string_view text) {
  std::string out(text);
  for (char& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return out;
}

// One `case` of a switch in the core: statements that start with a blank go on lines of their
// own, others on the case's line.
std::string CaseText(const TermTypeInfo& info, const char* statements) {
  std::string out = "    case TFX_T_" + Upper(info.name) + ":";
  if (statements[0] == ' ') {
    out += "\n";
  } else {
    out += " ";
  }
  out += statements;
  out += "\n";
  return out;
}

// The lines of the core that come from the term-type table (term_types.cpp).
std::string TermTemplateLines(std::string_view marker) {
  std::string out;
  if (marker == "@term_enum") {
    // The TFX_T_* constants in TermType order (the numbers of FORMAT.md), then their count.
    std::string line = " ";
    out = "enum {\n";
    std::vector<std::string> names;
    for (const TermTypeInfo& info : TermTypes()) names.push_back("TFX_T_" + Upper(info.name));
    names.push_back("TFX_T_COUNT");
    for (std::size_t i = 0; i < names.size(); ++i) {
      const std::string item = " " + names[i] + (i + 1 < names.size() ? "," : "");
      if (line.size() + item.size() > 100) {
        out += line + "\n";
        line = " ";
      }
      line += item;
    }
    return out + line + "\n};\n";
  }
  for (const TermTypeInfo& info : TermTypes()) {
    if (marker == "@term_membership_cases" && info.c_membership != nullptr) {
      out +=
          "@if " + std::string(info.name) + "\n" + CaseText(info, info.c_membership) + "@endif\n";
    } else if (marker == "@term_tsukamoto_cases" && info.c_tsukamoto != nullptr) {
      out += CaseText(info, info.c_tsukamoto);
    } else if (marker == "@term_vertex_count_cases" && info.piecewise_linear) {
      const std::string count = info.knot_count >= 0 ? std::to_string(info.knot_count)
                                : info.parameter_count >= 0
                                    ? std::to_string(info.parameter_count / info.knot_stride)
                                    : "t->n_params / " + std::to_string(info.knot_stride);
      out += CaseText(info, ("return " + count + ";").c_str());
    } else if (marker == "@term_vertex_cases" && info.piecewise_linear && info.knot_stride != 1) {
      out += CaseText(info, ("return q[" + std::to_string(info.knot_stride) + " * i];").c_str());
    }
  }
  return out;
}

// The shape types whose C statements use the locals `a` and `b`, for the @if of their
// declaration.
std::string TermsUsingAB() {
  std::string out;
  for (const TermTypeInfo& info : TermTypes()) {
    if (info.c_membership == nullptr) continue;
    const std::string_view code = info.c_membership;
    if (code.find("a = ") == std::string_view::npos && code.find("b = ") == std::string_view::npos)
      continue;
    if (!out.empty()) out += '|';
    out += info.name;
  }
  return out;
}

}  // namespace

const std::string& CoreTemplate() {
  static const std::string text = [] {
    std::istringstream lines(kExportCoreText);
    std::string line, out;
    while (std::getline(lines, line)) {
      if (line.rfind("@@", 0) == 0) continue;
      if (line.rfind("@term_", 0) == 0) {
        out += TermTemplateLines(line);
        continue;
      }
      const std::size_t at = line.find("@TERMS_USING_A_B@");
      if (at != std::string::npos) line.replace(at, 17, TermsUsingAB());
      out += line;
      out += '\n';
    }
    return out;
  }();
  return text;
}

std::set<std::string> AllCoreFeatures() {
  std::set<std::string> all;
  std::istringstream lines(CoreTemplate());
  std::string line;
  while (std::getline(lines, line)) {
    if (line.rfind("@if ", 0) != 0) continue;
    std::string names = line.substr(4);
    std::size_t start = 0;
    while (start <= names.size()) {
      std::size_t bar = names.find('|', start);
      if (bar == std::string::npos) bar = names.size();
      all.insert(names.substr(start, bar - start));
      start = bar + 1;
    }
  }
  return all;
}

std::string InstantiateCore(const std::set<std::string>& features, std::string_view prefix,
                            std::string_view real_type) {
  std::string lower(prefix), upper(prefix);
  for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  std::istringstream lines(CoreTemplate());
  std::string line, out;
  std::vector<bool> keep;  // one per open @if
  auto active = [&] {
    for (bool k : keep)
      if (!k) return false;
    return true;
  };
  while (std::getline(lines, line)) {
    if (line.rfind("@if ", 0) == 0) {
      bool any = false;
      std::string names = line.substr(4);
      std::size_t start = 0;
      while (start <= names.size()) {
        std::size_t bar = names.find('|', start);
        if (bar == std::string::npos) bar = names.size();
        any = any || features.count(names.substr(start, bar - start)) > 0;
        start = bar + 1;
      }
      keep.push_back(any);
      continue;
    }
    if (line.rfind("@endif", 0) == 0) {
      if (!keep.empty()) keep.pop_back();
      continue;
    }
    if (!active()) continue;
    std::string replaced;
    for (std::size_t i = 0; i < line.size();) {
      if (line.compare(i, 4, "tfx_") == 0) {
        replaced += lower + "_";
        i += 4;
      } else if (line.compare(i, 4, "TFX_") == 0) {
        replaced += upper + "_";
        i += 4;
      } else if (line.compare(i, 6, "@REAL@") == 0) {
        replaced += real_type;
        i += 6;
      } else {
        replaced += line[i++];
      }
    }
    out += replaced;
    out += '\n';
  }
  return out;
}

namespace {

bool NeedsMath(const std::set<std::string>& f) {
  for (const TermTypeInfo& info : TermTypes()) {
    if (info.c_needs_math && f.count(info.name)) return true;
  }
  static const char* const kMath[] = {"hedge_somewhat", "hedge_seldom", "exact", "tsukamoto",
                                      "function"};
  for (const char* m : kMath)
    if (f.count(m)) return true;
  return false;
}

struct Writer {
  bool cpp = false;
  bool single = false;
  std::string p;  // prefix_
  std::string P;  // PREFIX_
  std::string real() const { return single ? "float" : "double"; }

  // A literal of the scalar type, exact to the precision of the type.
  std::string Real(double v) const {
    if (std::isnan(v)) return P + "NAN";
    if (std::isinf(v)) return v > 0 ? P + "INF" : "(-" + P + "INF)";
    char buf[64];
    if (single) {
      std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(static_cast<float>(v)));
    } else {
      std::snprintf(buf, sizeof buf, "%.17g", v);
    }
    std::string s = buf;
    if (s.find_first_of(".e") == std::string::npos) s += ".0";
    if (single) s += "f";
    return s;
  }
  std::string Str(const std::string& s) const {
    std::string out = "\"";
    for (char c : s) {
      if (c == '"' || c == '\\') out += '\\';
      out += c;
    }
    return out + "\"";
  }
  std::string Const() const { return cpp ? "inline constexpr " : "static const "; }
};

template <typename T, typename F>
std::string Table(const Writer& w, const std::string& type, const std::string& name,
                  const std::vector<T>& rows, F row, const std::string& empty_row) {
  std::string out = w.Const() + type + " " + name + "[] = {";
  if (rows.empty()) {
    out += empty_row;
  } else {
    for (std::size_t i = 0; i < rows.size(); ++i) {
      out += (i % 4 == 0) ? "\n    " : " ";
      out += row(rows[i]);
      if (i + 1 < rows.size()) out += ",";
    }
  }
  return out + "};\n";
}

std::string Hex64(std::uint64_t v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "0x%016" PRIx64, v);
  return buf;
}

// "{a, b, c}" (built by appending: gcc 12 warns falsely on chains of operator+).
std::string Row(const std::vector<std::string>& fields) {
  std::string out = "{";
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (i) out += ", ";
    out += fields[i];
  }
  out += "}";
  return out;
}
std::string I(int v) { return std::to_string(v); }

// The Tsukamoto inverses of the sigmoid and the S/Z shapes are ill-conditioned near 0 and 1
// (dz/dw = 1 / (slope w (1 - w)) for the sigmoid): single-precision rounding of the degree alone
// moves them by more than 1e-5 of the range, so such outputs are exported in double only.
bool SinglePrecisionOk(const Model& model, std::vector<Diagnostic>* diagnostics) {
  bool ok = true;
  for (const System& s : model.systems) {
    for (const Variable& v : s.outputs) {
      const DefuzzifierType d = v.defuzzifier.type;
      if (d != DefuzzifierType::kWeightedAverage && d != DefuzzifierType::kWeightedSum) continue;
      bool all_tsk = true;
      for (const Term& t : v.terms) {
        all_tsk = all_tsk && TermTypeOf(t.type).consequent;
      }
      const bool tsk = v.defuzzifier.weighted == WeightedType::kTakagiSugeno ||
                       (v.defuzzifier.weighted == WeightedType::kAutomatic && all_tsk);
      if (tsk) continue;
      for (const Term& t : v.terms) {
        if (t.type != TermType::kSigmoid && t.type != TermType::kSShape &&
            t.type != TermType::kZShape)
          continue;
        Diagnostic diag;
        diag.file = model.source_name;
        diag.pos = t.pos;
        diag.message = "output '" + v.name + "': single precision cannot reproduce the Tsukamoto " +
                       "inverse of " + ToString(t.type) + " term '" + t.name +
                       "' to 1e-5 of the range (it amplifies rounding near degrees 0 and 1); " +
                       "export it in double precision";
        diagnostics->push_back(diag);
        ok = false;
        break;
      }
    }
  }
  return ok;
}

}  // namespace
}  // namespace detail

std::uint64_t Fnv1a64(std::string_view bytes) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

std::string DefaultExportPrefix(std::string_view source_name) {
  std::string base(source_name);
  std::size_t slash = base.find_last_of("/\\");
  if (slash != std::string::npos) base = base.substr(slash + 1);
  std::size_t dot = base.find('.');
  if (dot != std::string::npos) base = base.substr(0, dot);
  std::string out;
  for (char c : base) {
    out += std::isalnum(static_cast<unsigned char>(c))
               ? static_cast<char>(std::tolower(static_cast<unsigned char>(c)))
               : '_';
  }
  if (out.empty() || std::isdigit(static_cast<unsigned char>(out[0]))) out = "fis_" + out;
  return out;
}

bool ExportOptions::IsValid(std::string* why) const {
  if (!prefix.empty()) {
    bool ok = std::isalpha(static_cast<unsigned char>(prefix[0])) || prefix[0] == '_';
    for (char c : prefix) ok = ok && (std::isalnum(static_cast<unsigned char>(c)) || c == '_');
    if (!ok) {
      if (why) *why = "the prefix '" + prefix + "' is not a C identifier";
      return false;
    }
  }
  return true;
}

ExportResult ExportSource(const Model& model, const ExportOptions& options) {
  using namespace detail;
  ExportResult result;
  std::string why;
  if (!options.IsValid(&why)) {
    Diagnostic d;
    d.file = model.source_name;
    d.message = why;
    result.diagnostics.push_back(d);
    return result;
  }
  FlatProgram fp;
  if (!Flatten(model, &fp, &result.diagnostics)) return result;
  if (options.single_precision && !SinglePrecisionOk(model, &result.diagnostics)) return result;

  Writer w;
  w.cpp = options.language == ExportLanguage::kCpp;
  w.single = options.single_precision;
  std::string name = options.prefix.empty()
                         ? DefaultExportPrefix(options.source_name.empty() ? model.source_name
                                                                           : options.source_name)
                         : options.prefix;
  w.p = name + "_";
  w.P = name + "_";
  for (char& c : w.P) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  const std::string& p = w.p;
  const std::string& P = w.P;
  const std::string real = w.real();
  const bool state = fp.any_lock_previous;
  const int n_in = static_cast<int>(fp.inputs.size());
  const int n_out = static_cast<int>(fp.outputs.size());

  std::ostringstream o;
  std::string source = options.source_name.empty() ? model.source_name : options.source_name;
  o << "/* Generated by terrafis " << options.tool_version << " from " << source
    << "; do not edit.\n"
    << " * Source hash (FNV-1a 64 of the file's bytes): " << Hex64(Fnv1a64(options.source_text))
    << "\n"
    << " * " << (w.cpp ? "C++17" : "C99") << ", " << real
    << " precision; no allocation, no mutable globals"
    << (NeedsMath(fp.features) ? ", needs only <math.h>" : ", needs no library") << ".\n *\n"
    << " * Entry point:\n";
  std::string in_decl =
      w.cpp ? "const " + real + " in[N_IN]" : "const " + real + " in[" + P + "N_IN]";
  std::string out_decl = w.cpp ? real + " out[N_OUT]" : real + " out[" + P + "N_OUT]";
  if (w.cpp) {
    o << " *   void " << name << "::eval(" << in_decl << ", " << out_decl
      << (state ? ", " + name + "::State* state" : "") << ");\n";
  } else {
    o << " *   void " << p << "eval(" << in_decl << ", " << out_decl
      << (state ? ", " + p + "state* state" : "") << ");\n";
  }
  if (state) {
    o << " * Outputs that keep their previous value read and update `state`; initialise it with "
      << (w.cpp ? name + "::State{}.reset()" : p + "state_init()")
      << " (a null state behaves as if there were no previous value).\n";
  }
  o << " * Thread-safe and reentrant: all working memory is on the caller's stack.\n *\n"
    << " * Inputs (in[]):\n";
  for (int i = 0; i < n_in; ++i)
    o << " *   " << i << "  " << fp.inputs[i].name << "  [" << fp.inputs[i].min << ", "
      << fp.inputs[i].max << "]\n";
  o << " * Outputs (out[]):\n";
  for (int i = 0; i < n_out; ++i)
    o << " *   " << i << "  " << fp.outputs[i].name << "  [" << fp.outputs[i].min << ", "
      << fp.outputs[i].max << "]\n";
  o << " */\n";

  std::string guard = P + "H_";
  if (w.cpp) {
    o << "#pragma once\n\n#include <cmath>\n#include <limits>\n\nnamespace " << name << " {\n\n";
  } else {
    o << "#ifndef " << guard << "\n#define " << guard << "\n\n";
    if (NeedsMath(fp.features)) o << "#include <math.h>\n\n";
  }

  // Scalar helpers the core expects.
  o << "#define " << P << "FN " << (w.cpp ? "inline" : "static inline") << "\n";
  o << "#define " << P << "K(x) " << (w.single ? "x##f" : "x") << "\n";
  o << "#define " << P << "TINY " << (w.single ? "1e-37f" : "1e-300") << "\n";
  o << "#define " << P << "TIE " << (w.single ? "4e-6f" : "1e-12") << "\n";
  if (w.cpp) {
    o << "#define " << P << "NAN std::numeric_limits<" << real << ">::quiet_NaN()\n";
    o << "#define " << P << "INF std::numeric_limits<" << real << ">::infinity()\n";
  } else {
    o << "#define " << P << "NAN (" << P << "K(0.0) / " << P << "K(0.0))\n";
    o << "#define " << P << "INF (" << P << "K(1.0) / " << P << "K(0.0))\n";
  }
  static const char* const kMathFns[] = {
      "exp",  "sqrt", "log",  "log10", "cos",  "sin",   "tan",  "asin",  "acos",  "atan",  "atan2",
      "sinh", "cosh", "tanh", "pow",   "fmod", "floor", "ceil", "log1p", "acosh", "asinh", "atanh"};
  for (const char* f : kMathFns) {
    std::string up = f;
    for (char& c : up) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    o << "#define " << P << up << " " << (w.cpp ? "std::" : "") << f
      << (w.single && !w.cpp ? "f" : "") << "\n";
  }
  if (fp.features.count("function"))
    o << "#define " << P << "FORMULA_STACK " << fp.formula_stack << "\n";
  o << "\n" << InstantiateCore(fp.features, name, real) << "\n";

  // Constants describing the interface.
  if (w.cpp) {
    o << "inline constexpr int N_IN = " << n_in << ";\ninline constexpr int N_OUT = " << n_out
      << ";\n";
  } else {
    o << "#define " << P << "N_IN " << n_in << "\n#define " << P << "N_OUT " << n_out << "\n";
  }
  std::string n_in_s = w.cpp ? "N_IN" : P + "N_IN";
  std::string n_out_s = w.cpp ? "N_OUT" : P + "N_OUT";
  // The interface as data: constexpr arrays in C++; in C, macros that expand to initialisers
  // (`static const char* const names[] = TRAV_INPUT_NAMES;`), so that a file that does not use
  // them has no unused constants.
  auto names = [&](const std::string& what, const std::vector<FlatIo>& io, const std::string& n) {
    if (io.empty()) return;
    std::string upper = what;
    for (char& ch : upper) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    auto list = [&](auto item) {
      std::string out = "{";
      for (std::size_t i = 0; i < io.size(); ++i) {
        if (i) out += ", ";
        out += item(io[i]);
      }
      return out + "}";
    };
    const std::string names_list = list([&](const FlatIo& x) { return w.Str(x.name); });
    const std::string min_list = list([&](const FlatIo& x) { return w.Real(x.min); });
    const std::string max_list = list([&](const FlatIo& x) { return w.Real(x.max); });
    if (w.cpp) {
      o << "inline constexpr const char* const " << p << what << "_names[" << n
        << "] = " << names_list << ";\n"
        << "inline constexpr " << real << " " << p << what << "_min[" << n << "] = " << min_list
        << ";\n"
        << "inline constexpr " << real << " " << p << what << "_max[" << n << "] = " << max_list
        << ";\n";
    } else {
      o << "#define " << P << upper << "_NAMES " << names_list << "\n"
        << "#define " << P << upper << "_MIN " << min_list << "\n"
        << "#define " << P << upper << "_MAX " << max_list << "\n";
    }
  };
  names("input", fp.inputs, n_in_s);
  names("output", fp.outputs, n_out_s);
  if (w.cpp) {
    o << "inline constexpr char source_hash[] = \"" << Hex64(Fnv1a64(options.source_text))
      << "\";\n\n";
  } else {
    o << "#define " << P << "SOURCE_HASH \"" << Hex64(Fnv1a64(options.source_text)) << "\"\n\n";
  }

  // The tables.
  o << Table(
      w, real, p + "params", fp.params, [&](double v) { return w.Real(v); }, w.Real(0));
  o << Table(
      w, p + "term", p + "terms", fp.terms,
      [&](const FlatTerm& t) {
        return Row({I(t.type), I(t.first_param), I(t.n_params), I(t.tsk), w.Real(t.height)});
      },
      Row({"0", "0", "0", "0", w.Real(0)}));
  o << Table(
      w, p + "var", p + "vars", fp.vars,
      [&](const FlatVar& v) {
        return Row({w.Real(v.min), w.Real(v.max), I(v.slot), I(v.clamp), I(v.first_term),
                    I(v.n_terms), I(v.aggregation), I(v.defuzzifier), I(v.resolution),
                    w.Real(v.default_value), I(v.lock_previous), I(v.first_nan_dep),
                    I(v.n_nan_deps), I(v.first_act), I(v.n_act)});
      },
      Row({w.Real(0), w.Real(0), "0", "0", "0", "0", "0", "0", "0", w.Real(0), "0", "0", "0", "0",
           "0"}));
  o << Table(
      w, "int", p + "code", fp.code, [](int c) { return I(c); }, "0");
  o << Table(
      w, p + "rule", p + "rules", fp.rules,
      [&](const FlatRule& r) {
        return Row({I(r.antecedent), I(r.first_consequent), I(r.n_consequents), w.Real(r.weight)});
      },
      Row({"0", "0", "0", w.Real(0)}));
  o << Table(
      w, p + "block", p + "blocks", fp.blocks,
      [](const FlatBlock& b) {
        return Row(
            {I(b.conjunction), I(b.disjunction), I(b.implication), I(b.first_rule), I(b.n_rules)});
      },
      "{0, 0, 0, 0, 0}");
  o << Table(
      w, p + "system", p + "systems", fp.systems,
      [](const FlatSystem& s) {
        return Row({I(s.first_input), I(s.n_inputs), I(s.first_output), I(s.n_outputs),
                    I(s.first_block), I(s.n_blocks)});
      },
      "{0, 0, 0, 0, 0, 0}");
  o << w.Const() << p << "program " << p << "tables = {" << p << "params, " << p << "terms, " << p
    << "vars, " << p << "code, " << p << "rules, " << p << "blocks, " << p << "systems, "
    << fp.systems.size() << ", " << n_in << ", " << n_out << ", " << fp.n_slots << ", " << fp.n_acts
    << ", " << fp.stack_size << "};\n\n";

  // State and entry point.
  std::string fn = w.cpp ? "inline " : "static inline ";
  std::string state_type = w.cpp ? "State" : p + "state";
  if (state) {
    if (w.cpp) {
      o << "/* Previous values of the outputs that keep them (NaN: none yet). */\n"
        << "struct State {\n  " << real << " previous[N_OUT > 0 ? N_OUT : 1];\n"
        << "  State() { reset(); }\n"
        << "  State& reset() {\n    for (int i = 0; i < N_OUT; ++i) previous[i] = " << P
        << "NAN;\n    return *this;\n  }\n};\n\n";
    } else {
      o << "/* Previous values of the outputs that keep them (NaN: none yet). */\n"
        << "typedef struct {\n  " << real << " previous[" << P << "N_OUT];\n} " << p << "state;\n\n"
        << fn << "void " << p << "state_init(" << p << "state* state) {\n  int i;\n"
        << "  for (i = 0; i < " << P << "N_OUT; ++i) state->previous[i] = " << P << "NAN;\n}\n\n";
    }
  }
  o << "/* Evaluates every system of " << source
    << " once: in[] as listed above, out[] likewise. */\n";
  o << fn << "void " << (w.cpp ? std::string("eval") : p + "eval") << "(" << in_decl << ", "
    << out_decl << (state ? ", " + state_type + "* state" : "") << ") {\n";
  o << "  " << real << " slot[" << std::max(fp.n_slots, 1) << "], act_deg[" << fp.n_acts
    << "], stack[" << fp.stack_size << "], line_a[" << fp.n_acts << "], line_b[" << fp.n_acts
    << "];\n";
  o << "  int act_term[" << fp.n_acts << "], act_impl[" << fp.n_acts << "], act_n["
    << std::max(n_out, 1) << "];\n";
  o << "  " << p << "work w;\n";
  o << "  w.slot = slot;\n  w.act_deg = act_deg;\n  w.act_term = act_term;\n"
    << "  w.act_impl = act_impl;\n  w.act_n = act_n;\n  w.stack = stack;\n"
    << "  w.line_a = line_a;\n  w.line_b = line_b;\n";
  o << "  " << p << "run(&" << p << "tables, in, out, "
    << (state ? "state ? state->previous : 0" : "0") << ", &w);\n}\n";
  if (w.cpp) {
    o << "\n}  // namespace " << name << "\n";
  } else {
    o << "\n#endif /* " << guard << " */\n";
  }
  result.text = o.str();
  result.ok = true;
  return result;
}

}  // namespace terrafis::fis
