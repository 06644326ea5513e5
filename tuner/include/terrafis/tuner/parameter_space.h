// The tuner's search space: which membership-function parameters move, and the reparametrisation
// that the optimiser sees as the unit box.
//
// Howard et al. (2001) move four parameters per trapezoid: the bounds of its support and core,
// a <= b <= c <= d inside the variable's range. Rejecting points that break the order makes a
// simplex search stall at the boundary, so the order and the range hold by construction instead:
// the optimiser sees each free parameter as a coordinate u in the unit box, read as a position
// min + u (max - min) in the range, and a term's positions are sorted before they are written:
//
//   (a, b, c, d) = sort(min + u_1 R, min + u_2 R, min + u_3 R, min + u_4 R),   R = max - min.
//
// Every point of the box [0, 1]^n is a valid system, every valid term has a point (its own
// positions), and the map is continuous (where two coordinates cross, the sorted values trade
// places without a jump). Unlike a chain of fractions ("stick breaking") it does not couple the
// parameters, so the simplex sees each parameter as one coordinate. A side that stands vertically
// on the range bound (a == b == min: a left shoulder; c == d == max: a right shoulder) stays there
// when `pin_open_sides` is set, so that tuning cannot open a gap at the end of the range where the
// nominal system had full membership. The numbers of Takagi–Sugeno consequents (a constant, a
// linear term's coefficients and intercept) have no order: each moves in an interval centred on
// its nominal value, half as wide as the larger of its size and what moves the output across its
// range (the output's range for a constant or an intercept, divided by the input's range for a
// coefficient).
#pragma once

#include <string>
#include <vector>

#include "terrafis/fis/model.h"

namespace terrafis::tuner {

// One tuned term: where it is in the model and how its parameters map from the box.
struct TunedTerm {
  int system = -1;
  bool output = false;  // an output variable's term (inputs are the usual case)
  int variable = -1;
  int term = -1;
  std::string name;  // "variable.term" (inputs) or "system.variable.term" (outputs)
  fis::TermType type = fis::TermType::kTrapezoid;
  double min = 0.0, max = 1.0;  // the variable's range
  // Per parameter of the term: index into the box vector, or -1 when the parameter is pinned
  // (then `pinned_value` holds it).
  std::vector<int> box_index;
  std::vector<double> pinned_value;
  // Width bounds of a spread parameter (gaussian sigma, bell width), in model units.
  double spread_min = 0.0, spread_max = 0.0;
  // Takagi–Sugeno consequents (constant, linear): per parameter the interval its box coordinate
  // spans, centred on the nominal value.
  std::vector<double> coefficient_min, coefficient_max;
  int linear_inputs =
      0;  // a linear term's system inputs: its parameters past them are the intercept
};

struct ParameterSpaceOptions {
  // Glob patterns naming terms (`*` and `?` never match a '.'): "variable.term" names terms of
  // input variables, "variable" every term of an input variable, "system.variable.term" any
  // variable's terms, outputs included.
  // Empty: the file's own tuning marks (`tune` on a term or a variable) say what moves.
  std::vector<std::string> patterns;
  bool pin_open_sides = true;
};

class ParameterSpace {
 public:
  // Builds the space for `model`. Returns false and sets `error` when nothing can be tuned, a
  // pattern matches no term, or a selected term has a type that cannot be tuned.
  static bool Build(const fis::Model& model, const ParameterSpaceOptions& options,
                    ParameterSpace* space, std::string* error);

  std::size_t dimension() const { return dimension_; }
  const std::vector<TunedTerm>& terms() const { return terms_; }

  // The box point of `model`'s current parameters (inverse map). Parameters out of the range are
  // clamped into it and parameters out of order sorted, and `adjusted` (if given) lists those
  // terms.
  std::vector<double> ToBox(const fis::Model& model,
                            std::vector<std::string>* adjusted = nullptr) const;

  // Writes the parameters of box point `u` into `model` (which has the structure the space was
  // built from). Coordinates outside [0, 1] are clamped, so every `u` gives valid terms.
  void Apply(const double* u, fis::Model* model) const;

  // Label of box coordinate i: "roughness.SMOOTH[2]" (the term's parameter index).
  std::string CoordinateName(std::size_t i) const;

  // The term and parameter index a box coordinate moves.
  struct Coordinate {
    int term = -1;  // index into terms()
    int parameter = -1;
  };
  const std::vector<Coordinate>& coordinates() const { return coordinates_; }

 private:
  std::vector<TunedTerm> terms_;
  std::vector<Coordinate> coordinates_;
  std::size_t dimension_ = 0;
};

// Whether the term's parameters are valid for its type within [min, max]: ordered types in order
// and inside the range, spreads positive, centres inside the range. What the reparametrisation
// guarantees for every tuned term; `why` (if given) says what is wrong.
bool IsValidTerm(const fis::Term& term, double min, double max, std::string* why = nullptr);

// Whether a term type can be tuned.
bool IsTunable(fis::TermType type);

}  // namespace terrafis::tuner
