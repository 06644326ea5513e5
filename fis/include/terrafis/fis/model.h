// The semantic model of a fuzzy system file: what every importer produces and every exporter reads.
//
// A `Model` is one file: one or more `System`s evaluated in order. Within a file a name denotes one
// quantity: an input of a later system whose name equals an output of an earlier system reads that
// output's crisp (defuzzified) value (the file's chaining); inputs of the same name in several
// systems are one external input of the file. The model is plain data (no behaviour beyond lookups)
// so that the .rules checker, the FLL/FIS/FCL importers, the tuner and the exporters all share it;
// the compiler (`program.h`) turns a checked model into a flat program for evaluation.
#pragma once

#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace terrafis::fis {

// A position in a source file; line and column are 1-based, 0 means unknown (e.g. built in code).
struct SourcePos {
  int line = 0;
  int column = 0;
  friend bool operator==(const SourcePos&, const SourcePos&) = default;
};

// A byte range [offset, offset + length) of the source text, used to rewrite numbers in place.
struct SourceSpan {
  std::size_t offset = 0;
  std::size_t length = 0;
  bool valid() const { return length > 0; }
};

// Membership function shapes. Parameter meaning per type (fuzzylite 6 conventions where it has
// the type); every type also has `Term::height` (default 1) that scales the membership. What each
// type is in every format, and its maths, is its entry in fis/src/term_types.cpp
// (terrafis/fis/term_types.h). New types go last: the numbers are those of exported images.
enum class TermType {
  kTrapezoid,          // a b c d: support [a, d], core [b, c]; a == b or c == d give vertical sides
  kTriangle,           // a b c: support [a, c], peak b
  kLeftShoulder,       // a b: 1 for x <= a, falling linearly to 0 at b (open to the left)
  kRightShoulder,      // a b: 0 for x <= a, rising linearly to 1 at b and beyond (open right)
  kRectangle,          // start end: 1 inside [start, end]
  kGaussian,           // mean sigma
  kGaussianProduct,    // meanA sigmaA meanB sigmaB
  kBell,               // center width slope (generalized bell)
  kSigmoid,            // inflection slope
  kSigmoidDifference,  // left rising falling right
  kSigmoidProduct,     // left rising falling right
  kPiShape,            // bottomLeft topLeft topRight bottomRight
  kSShape,             // start end
  kZShape,             // start end
  kRamp,               // start end (rising if start < end, falling otherwise)
  kCosine,             // center width
  kConcave,            // inflection end
  kSpike,              // center width
  kBinary,             // start direction
  kDiscrete,           // x1 y1 x2 y2 … (piecewise linear through the points, flat outside)
  kConstant,           // value (TSK consequent)
  kLinear,             // c_1 … c_n k: c·(the system's inputs, in order) + k (TSK consequent)
  kFunction,           // `Term::formula` over the file's variable names (fuzzylite's Function)
  kSemiEllipse,        // start end: the upper half of an ellipse over [start, end], 1 at its middle
};

struct Term {
  std::string name;
  TermType type = TermType::kTrapezoid;
  std::vector<double> params;
  double height = 1.0;
  std::string formula;  // kFunction only
  bool tune = false;    // the tuner may move this term's parameters
  SourcePos pos;
  std::vector<SourceSpan> param_spans;  // per parameter, when read from a .rules file
};

// T-norms (conjunction, implication) and S-norms (disjunction, aggregation), as fuzzylite 6 names
// them.
enum class TNorm {
  kNone,
  kMinimum,
  kAlgebraicProduct,
  kBoundedDifference,
  kDrasticProduct,
  kEinsteinProduct,
  kHamacherProduct,
  kNilpotentMinimum,
};
enum class SNorm {
  kNone,
  kMaximum,
  kAlgebraicSum,
  kBoundedSum,
  kDrasticSum,
  kEinsteinSum,
  kHamacherSum,
  kNilpotentMaximum,
  kNormalizedSum,
  kUnboundedSum,
};

enum class DefuzzifierType {
  kCentroid,
  kBisector,
  kMeanOfMaximum,  // also Ravari et al.'s "max criterion"
  kSmallestOfMaximum,
  kLargestOfMaximum,
  kWeightedAverage,
  kWeightedSum,
};
// For the weighted defuzzifiers: how a consequent term gives its value (fuzzylite's WeightedAverage
// types). kAutomatic infers TSK when every term is constant/linear/function, Tsukamoto otherwise.
enum class WeightedType { kAutomatic, kTakagiSugeno, kTsukamoto };

struct Defuzzifier {
  DefuzzifierType type = DefuzzifierType::kCentroid;
  int resolution = 0;  // integral defuzzifiers: 0 = exact (analytic), N > 0 = N midpoint samples
  WeightedType weighted = WeightedType::kAutomatic;
};

enum class Hedge { kNot, kVery, kSomewhat, kExtremely, kSeldom, kAny };

struct Variable {
  std::string name;
  std::string description;
  double min = 0.0;
  double max = 1.0;
  bool enabled = true;
  bool clamp =
      false;  // fuzzylite's lock-range: inputs are clamped before fuzzification, outputs after
  bool tune = false;  // the tuner may move every term of this variable
  std::vector<Term> terms;
  SourcePos pos;
  SourceSpan min_span, max_span;

  // Output variables only.
  SNorm aggregation = SNorm::kMaximum;
  Defuzzifier defuzzifier;
  // What the output returns when no rule fired (no degree above 1e-6) or defuzzification failed:
  // the previous valid value if `lock_previous` and there is one (kept in the caller's state),
  // otherwise `default_value` (NaN allowed).
  double default_value = std::numeric_limits<double>::quiet_NaN();
  bool lock_previous = false;

  int FindTerm(const std::string& term_name) const;  // -1 when absent
};

// A reference to a variable of the enclosing system.
struct VariableRef {
  bool output = false;  // an output variable in an antecedent reads the activation degree of
                        // its term (fuzzylite's chaining), not its crisp value
  int index = -1;
  friend bool operator==(const VariableRef&, const VariableRef&) = default;
};

// A rule antecedent: a tree of propositions joined by and/or/not.
struct Expression {
  enum class Kind { kProposition, kAnd, kOr, kNot };
  Kind kind = Kind::kProposition;
  // kProposition: `variable is [hedges…] term`; hedges in written order (outermost first);
  // `term` is -1 for `is any`.
  VariableRef variable;
  std::vector<Hedge> hedges;
  int term = -1;
  // kAnd / kOr: two children; kNot: one child.
  std::vector<Expression> children;
  SourcePos pos;
};

struct Consequent {
  int output = -1;  // index into System::outputs
  int term = -1;
  std::vector<Hedge> hedges;
  SourcePos pos;
};

struct Rule {
  Expression antecedent;
  std::vector<Consequent> consequents;
  double weight = 1.0;
  std::string text;  // as written, for explanations and messages
  SourcePos pos;
};

enum class Activation { kGeneral };

struct RuleBlock {
  std::string name;
  std::string description;
  bool enabled = true;
  TNorm conjunction = TNorm::kMinimum;
  SNorm disjunction = SNorm::kMaximum;
  TNorm implication = TNorm::kMinimum;
  Activation activation = Activation::kGeneral;
  std::vector<Rule> rules;
  SourcePos pos;
};

enum class SystemType { kMamdani, kTakagiSugeno, kTsukamoto };

struct System {
  std::string name;
  std::string description;
  SystemType type = SystemType::kMamdani;
  std::vector<Variable> inputs;
  std::vector<Variable> outputs;
  std::vector<RuleBlock> blocks;
  SourcePos pos;

  int FindInput(const std::string& variable_name) const;   // -1 when absent
  int FindOutput(const std::string& variable_name) const;  // -1 when absent
};

struct Model {
  std::string source_name;  // file name, for messages
  std::vector<System> systems;

  int FindSystem(const std::string& system_name) const;  // -1 when absent
};

// Membership degree of `term` at `x` (fuzzylite 6 semantics; NaN in, NaN out). Constant, Linear and
// Function terms need the system's input values and are not valid here: they return NaN.
double Membership(const Term& term, double x);

// Spelling used by the .rules language and by messages ("trapezoid", "min", "centroid", …).
const char* ToString(TermType type);
const char* ToString(TNorm norm);
const char* ToString(SNorm norm);
const char* ToString(DefuzzifierType type);
const char* ToString(Hedge hedge);

// The number of parameters a term type takes; -1 for variable-length (discrete, linear).
int ParameterCount(TermType type);

}  // namespace terrafis::fis
