// The reparametrisation of tuned membership functions (see parameter_space.h for the scheme).
#include "terrafis/tuner/parameter_space.h"

#include <algorithm>
#include <cmath>
#include <string_view>

#include "terrafis/fis/term_types.h"

namespace terrafis::tuner {
namespace {

enum class Shape { kOrdered, kSpread, kCoefficient, kNone };

// Ordered points (fis/term_types.h) stay in order; a gaussian's and a bell's centre and spread
// move apart; the Takagi–Sugeno consequents' numbers move each in its own interval.
Shape ShapeOf(fis::TermType type) {
  if (fis::TermTypeOf(type).ordered) return Shape::kOrdered;
  switch (type) {
    case fis::TermType::kGaussian:
    case fis::TermType::kBell:
      return Shape::kSpread;
    case fis::TermType::kConstant:
    case fis::TermType::kLinear:
      return Shape::kCoefficient;
    default:
      return Shape::kNone;
  }
}

// "trapezoid, triangle, …, constant and linear": the types IsTunable() accepts, in table order.
std::string TunableTypes() {
  std::vector<std::string> names;
  for (const fis::TermTypeInfo& info : fis::TermTypes()) {
    if (ShapeOf(info.type) != Shape::kNone) names.push_back(info.name);
  }
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    out += i == 0 ? "" : i + 1 == names.size() ? " and " : ", ";
    out += names[i];
  }
  return out;
}

// How many parameters the reparametrisation moves: a bell's slope stays as written.
int MovedCount(const fis::Term& term) {
  if (term.type == fis::TermType::kBell) return 2;
  return static_cast<int>(term.params.size());
}

// A glob over dotted names: `*` matches any run of characters within one component (never a
// '.'), `?` one such character; so "roughness.*" names the terms of the input `roughness`, not
// those of a system called roughness.
bool Glob(std::string_view pattern, std::string_view name) {
  if (pattern.empty()) return name.empty();
  if (pattern[0] == '*') {
    for (std::size_t skip = 0;; ++skip) {
      if (Glob(pattern.substr(1), name.substr(skip))) return true;
      if (skip == name.size() || name[skip] == '.') return false;
    }
  }
  if (name.empty()) return false;
  if (pattern[0] == '?' ? name[0] == '.' : pattern[0] != name[0]) return false;
  return Glob(pattern.substr(1), name.substr(1));
}

bool Matches(const std::string& pattern, const std::vector<std::string>& names) {
  for (const std::string& name : names) {
    if (Glob(pattern, name)) return true;
  }
  return false;
}

std::string ParameterLetter(fis::TermType type, int index, int linear_inputs) {
  static const char* kLetters[] = {"a", "b", "c", "d"};
  if (type == fis::TermType::kGaussian) return index == 0 ? "mean" : "sigma";
  if (type == fis::TermType::kBell) return index == 0 ? "center" : "width";
  if (type == fis::TermType::kConstant) return "value";
  if (type == fis::TermType::kLinear) {
    if (index >= linear_inputs) return "k";
    std::string name = "c";  // appended piecewise: `"c" + string&&` trips GCC 12's -Wrestrict
    name += std::to_string(index + 1);
    return name;
  }
  return index < 4 ? kLetters[index] : "?";
}

double Clamp01(double u) {
  if (!(u >= 0.0)) return 0.0;  // NaN too
  return u > 1.0 ? 1.0 : u;
}

}  // namespace

bool IsTunable(fis::TermType type) { return ShapeOf(type) != Shape::kNone; }

bool IsValidTerm(const fis::Term& term, double min, double max, std::string* why) {
  auto fail = [&](std::string message) {
    if (why != nullptr) *why = std::move(message);
    return false;
  };
  const int expected = fis::ParameterCount(term.type);
  if (expected >= 0 && static_cast<int>(term.params.size()) != expected) {
    return fail("expected " + std::to_string(expected) + " parameters, found " +
                std::to_string(term.params.size()));
  }
  switch (ShapeOf(term.type)) {
    case Shape::kOrdered:
      for (std::size_t i = 0; i < term.params.size(); ++i) {
        const double p = term.params[i];
        if (!(p >= min && p <= max)) {
          return fail("parameter " + std::to_string(i + 1) + " (" + std::to_string(p) +
                      ") is outside the range");
        }
        if (i > 0 && p < term.params[i - 1]) {
          return fail("parameter " + std::to_string(i + 1) + " is below parameter " +
                      std::to_string(i));
        }
      }
      return true;
    case Shape::kSpread:
      if (!(term.params[0] >= min && term.params[0] <= max))
        return fail("centre outside the range");
      if (!(term.params[1] > 0.0) || !std::isfinite(term.params[1])) {
        return fail("spread is not positive");
      }
      return true;
    case Shape::kCoefficient:
      for (std::size_t i = 0; i < term.params.size(); ++i) {
        if (!std::isfinite(term.params[i])) {
          return fail("parameter " + std::to_string(i + 1) + " is not a finite number");
        }
      }
      return true;
    case Shape::kNone:
      return true;
  }
  return true;
}

bool ParameterSpace::Build(const fis::Model& model, const ParameterSpaceOptions& options,
                           ParameterSpace* space, std::string* error) {
  *space = ParameterSpace{};
  std::vector<bool> pattern_used(options.patterns.size(), false);
  for (std::size_t s = 0; s < model.systems.size(); ++s) {
    const fis::System& system = model.systems[s];
    for (int kind = 0; kind < 2; ++kind) {
      const bool output = kind == 1;
      const std::vector<fis::Variable>& variables = output ? system.outputs : system.inputs;
      for (std::size_t v = 0; v < variables.size(); ++v) {
        const fis::Variable& variable = variables[v];
        for (std::size_t t = 0; t < variable.terms.size(); ++t) {
          const fis::Term& term = variable.terms[t];
          const std::string qualified = system.name + "." + variable.name + "." + term.name;
          const std::string short_name = variable.name + "." + term.name;
          bool selected = false;
          if (options.patterns.empty()) {
            selected = term.tune || variable.tune;
          } else {
            std::vector<std::string> names = {qualified};
            if (!output) {
              names.push_back(short_name);
              names.push_back(variable.name);
            }
            for (std::size_t p = 0; p < options.patterns.size(); ++p) {
              if (Matches(options.patterns[p], names)) {
                selected = true;
                pattern_used[p] = true;
              }
            }
          }
          if (!selected) continue;
          TunedTerm tuned;
          tuned.system = static_cast<int>(s);
          tuned.output = output;
          tuned.variable = static_cast<int>(v);
          tuned.term = static_cast<int>(t);
          tuned.name = output ? qualified : short_name;
          tuned.type = term.type;
          tuned.min = variable.min;
          tuned.max = variable.max;
          if (!IsTunable(term.type)) {
            *error = "term '" + tuned.name + "' is a " + fis::ToString(term.type) +
                     ": the tuner moves " + TunableTypes() + " terms";
            return false;
          }
          const int expected = fis::ParameterCount(term.type);
          if (expected >= 0 && static_cast<int>(term.params.size()) != expected) {
            *error = "term '" + tuned.name + "' has " + std::to_string(term.params.size()) +
                     " parameters, a " + fis::ToString(term.type) + " takes " +
                     std::to_string(expected);
            return false;
          }
          if (!(variable.min < variable.max)) {
            *error = "variable '" + variable.name + "' has an empty range";
            return false;
          }
          const int n = static_cast<int>(term.params.size());
          tuned.box_index.assign(n, -1);
          tuned.pinned_value.assign(n, 0.0);
          const int moved = MovedCount(term);
          std::vector<bool> pinned(n, false);
          for (int i = moved; i < n; ++i) {
            pinned[i] = true;  // e.g. a bell's slope
            tuned.pinned_value[i] = term.params[i];
          }
          if (ShapeOf(term.type) == Shape::kOrdered && options.pin_open_sides) {
            int prefix = 0;
            while (prefix < n && term.params[prefix] == variable.min) ++prefix;
            if (prefix >= 2) {
              for (int i = 0; i < prefix; ++i) {
                pinned[i] = true;
                tuned.pinned_value[i] = variable.min;
              }
            }
            int suffix = 0;
            while (suffix < n && term.params[n - 1 - suffix] == variable.max) ++suffix;
            if (suffix >= 2) {
              for (int i = n - suffix; i < n; ++i) {
                pinned[i] = true;
                tuned.pinned_value[i] = variable.max;
              }
            }
          }
          if (ShapeOf(term.type) == Shape::kCoefficient) {
            // Each number in an interval centred on its nominal value, as wide as the larger of
            // twice its size and what moves the output across its range: R_out for a constant
            // or an intercept, R_out / R_input for a coefficient of an input.
            const double out_range = variable.max - variable.min;
            const std::size_t inputs = system.inputs.size();
            tuned.linear_inputs = static_cast<int>(inputs);
            for (int i = 0; i < n; ++i) {
              const double c = term.params[i];
              double scale = out_range;
              // A linear term's first parameters are the coefficients of the system's inputs,
              // a last one past them the intercept.
              if (term.type == fis::TermType::kLinear && static_cast<std::size_t>(i) < inputs) {
                const fis::Variable& in = system.inputs[static_cast<std::size_t>(i)];
                if (in.max > in.min) scale = out_range / (in.max - in.min);
              }
              const double half = std::max(std::abs(c), scale);
              tuned.coefficient_min.push_back(c - half);
              tuned.coefficient_max.push_back(c + half);
            }
          }
          if (ShapeOf(term.type) == Shape::kSpread) {
            const double range = variable.max - variable.min;
            const double spread = term.params[1];
            const bool usable = spread > 0.0 && std::isfinite(spread);
            tuned.spread_min = usable ? std::min(spread, range / 100.0) : range / 100.0;
            tuned.spread_max = usable ? std::max(spread, range) : range;
          }
          const int term_index = static_cast<int>(space->terms_.size());
          for (int i = 0; i < n; ++i) {
            if (pinned[i]) continue;
            tuned.box_index[i] = static_cast<int>(space->dimension_++);
            space->coordinates_.push_back({term_index, i});
          }
          space->terms_.push_back(std::move(tuned));
        }
      }
    }
  }
  for (std::size_t p = 0; p < options.patterns.size(); ++p) {
    if (!pattern_used[p]) {
      *error = "--params '" + options.patterns[p] +
               "' matches no term (input terms are named 'variable.term', e.g. 'slope.FLAT'; "
               "any variable's terms 'system.variable.term')";
      return false;
    }
  }
  if (space->terms_.empty()) {
    *error = "nothing to tune: no term or variable is marked 'tune' and no --params were given";
    return false;
  }
  if (space->dimension_ == 0) {
    *error =
        "the selected terms have no free parameter (their sides are pinned on the range bounds)";
    return false;
  }
  return true;
}

namespace {

const fis::Variable& VariableOf(const fis::Model& model, const TunedTerm& t) {
  const fis::System& system = model.systems[t.system];
  return t.output ? system.outputs[t.variable] : system.inputs[t.variable];
}
fis::Variable& VariableOf(fis::Model* model, const TunedTerm& t) {
  fis::System& system = model->systems[t.system];
  return t.output ? system.outputs[t.variable] : system.inputs[t.variable];
}

}  // namespace

std::vector<double> ParameterSpace::ToBox(const fis::Model& model,
                                          std::vector<std::string>* adjusted) const {
  std::vector<double> u(dimension_, 0.0);
  for (const TunedTerm& t : terms_) {
    const fis::Term& term = VariableOf(model, t).terms[t.term];
    const int n = static_cast<int>(t.box_index.size());
    bool moved = false;
    if (ShapeOf(t.type) == Shape::kOrdered) {
      // The valid parameters nearest to the written ones: clamped into the range, then sorted.
      std::vector<double> p(term.params.begin(), term.params.end());
      for (double& x : p) {
        const double clamped = std::clamp(std::isnan(x) ? t.min : x, t.min, t.max);
        if (clamped != x) moved = true;
        x = clamped;
      }
      if (!std::is_sorted(p.begin(), p.end())) {
        moved = true;
        std::sort(p.begin(), p.end());
      }
      for (int i = 0; i < n; ++i) {
        if (t.box_index[i] >= 0) u[t.box_index[i]] = (p[i] - t.min) / (t.max - t.min);
      }
    } else if (ShapeOf(t.type) == Shape::kCoefficient) {
      for (int i = 0; i < n; ++i) {
        if (t.box_index[i] < 0) continue;
        const double width = t.coefficient_max[i] - t.coefficient_min[i];
        const double fraction = (term.params[i] - t.coefficient_min[i]) / width;
        if (!(fraction >= 0.0 && fraction <= 1.0)) moved = true;
        u[t.box_index[i]] = Clamp01(fraction);
      }
    } else {  // spread: centre and width
      const double centre = term.params[0];
      if (t.box_index[0] >= 0) {
        const double fraction = (centre - t.min) / (t.max - t.min);
        if (!(fraction >= 0.0 && fraction <= 1.0)) moved = true;
        u[t.box_index[0]] = Clamp01(fraction);
      }
      if (t.box_index[1] >= 0) {
        const double width = t.spread_max - t.spread_min;
        const double fraction = width > 0.0 ? (term.params[1] - t.spread_min) / width : 0.0;
        if (!(fraction >= 0.0 && fraction <= 1.0)) moved = true;
        u[t.box_index[1]] = Clamp01(fraction);
      }
    }
    if (moved && adjusted != nullptr) adjusted->push_back(t.name);
  }
  return u;
}

void ParameterSpace::Apply(const double* u, fis::Model* model) const {
  double free_values[4];
  for (const TunedTerm& t : terms_) {
    fis::Term& term = VariableOf(model, t).terms[t.term];
    const int n = static_cast<int>(t.box_index.size());
    if (ShapeOf(t.type) == Shape::kOrdered) {
      // The free coordinates, as positions in the range, sorted; pinned parameters sit on the
      // range bounds, so they stay in order with any free values.
      int k = 0;
      for (int i = 0; i < n; ++i) {
        if (t.box_index[i] >= 0) {
          free_values[k++] =
              std::clamp(t.min + Clamp01(u[t.box_index[i]]) * (t.max - t.min), t.min, t.max);
        }
      }
      // Insertion sort: at most four values, and no allocation on this per-evaluation path.
      for (int i = 1; i < k; ++i) {
        for (int j = i; j > 0 && free_values[j] < free_values[j - 1]; --j) {
          std::swap(free_values[j], free_values[j - 1]);
        }
      }
      k = 0;
      for (int i = 0; i < n; ++i) {
        term.params[i] = t.box_index[i] >= 0 ? free_values[k++] : t.pinned_value[i];
      }
    } else if (ShapeOf(t.type) == Shape::kCoefficient) {
      for (int i = 0; i < n; ++i) {
        if (t.box_index[i] < 0) continue;
        term.params[i] = t.coefficient_min[i] +
                         Clamp01(u[t.box_index[i]]) * (t.coefficient_max[i] - t.coefficient_min[i]);
      }
    } else {
      if (t.box_index[0] >= 0) {
        term.params[0] =
            std::clamp(t.min + Clamp01(u[t.box_index[0]]) * (t.max - t.min), t.min, t.max);
      }
      if (t.box_index[1] >= 0) {
        term.params[1] =
            std::clamp(t.spread_min + Clamp01(u[t.box_index[1]]) * (t.spread_max - t.spread_min),
                       t.spread_min, t.spread_max);
      }
    }
  }
}

std::string ParameterSpace::CoordinateName(std::size_t i) const {
  const Coordinate& c = coordinates_[i];
  const TunedTerm& t = terms_[c.term];
  return t.name + "." + ParameterLetter(t.type, c.parameter, t.linear_inputs);
}

}  // namespace terrafis::tuner
