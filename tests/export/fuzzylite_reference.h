// Test-only bridge to libfuzzylite 6: builds a terrafis Model from a fuzzylite Engine (so that the
// fuzzylite examples can be exported) and evaluates the Engine itself as a reference.
#pragma once

#include <fl/Headers.h>

#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "terrafis/fis/model.h"

namespace terrafis::fis::testing {

inline TermType FlTermType(const std::string& cls) {
  static const std::pair<const char*, TermType> kTypes[] = {
      {"Trapezoid", TermType::kTrapezoid},
      {"Triangle", TermType::kTriangle},
      {"Rectangle", TermType::kRectangle},
      {"Gaussian", TermType::kGaussian},
      {"GaussianProduct", TermType::kGaussianProduct},
      {"Bell", TermType::kBell},
      {"Sigmoid", TermType::kSigmoid},
      {"SigmoidDifference", TermType::kSigmoidDifference},
      {"SigmoidProduct", TermType::kSigmoidProduct},
      {"PiShape", TermType::kPiShape},
      {"SShape", TermType::kSShape},
      {"ZShape", TermType::kZShape},
      {"Ramp", TermType::kRamp},
      {"Cosine", TermType::kCosine},
      {"Concave", TermType::kConcave},
      {"Spike", TermType::kSpike},
      {"Binary", TermType::kBinary},
      {"Discrete", TermType::kDiscrete},
      {"Constant", TermType::kConstant},
      {"Linear", TermType::kLinear},
      {"Function", TermType::kFunction}};
  for (const auto& [name, type] : kTypes)
    if (cls == name) return type;
  throw std::runtime_error("unknown fuzzylite term " + cls);
}

inline TNorm FlTNorm(const fl::TNorm* n) {
  if (!n) return TNorm::kNone;
  std::string c = n->className();
  if (c == "Minimum") return TNorm::kMinimum;
  if (c == "AlgebraicProduct") return TNorm::kAlgebraicProduct;
  if (c == "BoundedDifference") return TNorm::kBoundedDifference;
  if (c == "DrasticProduct") return TNorm::kDrasticProduct;
  if (c == "EinsteinProduct") return TNorm::kEinsteinProduct;
  if (c == "HamacherProduct") return TNorm::kHamacherProduct;
  if (c == "NilpotentMinimum") return TNorm::kNilpotentMinimum;
  throw std::runtime_error("unknown T-norm " + c);
}

inline SNorm FlSNorm(const fl::SNorm* n) {
  if (!n) return SNorm::kNone;
  std::string c = n->className();
  if (c == "Maximum") return SNorm::kMaximum;
  if (c == "AlgebraicSum") return SNorm::kAlgebraicSum;
  if (c == "BoundedSum") return SNorm::kBoundedSum;
  if (c == "DrasticSum") return SNorm::kDrasticSum;
  if (c == "EinsteinSum") return SNorm::kEinsteinSum;
  if (c == "HamacherSum") return SNorm::kHamacherSum;
  if (c == "NilpotentMaximum") return SNorm::kNilpotentMaximum;
  if (c == "NormalizedSum") return SNorm::kNormalizedSum;
  if (c == "UnboundedSum") return SNorm::kUnboundedSum;
  throw std::runtime_error("unknown S-norm " + c);
}

inline Hedge FlHedge(const std::string& name) {
  if (name == "not") return Hedge::kNot;
  if (name == "very") return Hedge::kVery;
  if (name == "somewhat") return Hedge::kSomewhat;
  if (name == "extremely") return Hedge::kExtremely;
  if (name == "seldom") return Hedge::kSeldom;
  if (name == "any") return Hedge::kAny;
  throw std::runtime_error("unknown hedge " + name);
}

inline Term FlTerm(const fl::Term* term) {
  Term t;
  t.name = term->getName();
  t.type = FlTermType(term->className());
  t.height = term->getHeight();
  if (t.type == TermType::kFunction) {
    t.formula = static_cast<const fl::Function*>(term)->getFormula();
  } else if (t.type == TermType::kLinear) {
    t.params = static_cast<const fl::Linear*>(term)->coefficients();
  } else if (t.type == TermType::kDiscrete) {
    for (const auto& xy : static_cast<const fl::Discrete*>(term)->xy()) {
      t.params.push_back(xy.first);
      t.params.push_back(xy.second);
    }
  } else {
    std::istringstream in(term->parameters());
    std::string word;
    while (in >> word) t.params.push_back(fl::Op::toScalar(word));
    int n = ParameterCount(t.type);
    if (n >= 0 && static_cast<int>(t.params.size()) > n) t.params.resize(n);
  }
  return t;
}

inline Variable FlVariable(const fl::Variable* v) {
  Variable out;
  out.name = v->getName();
  out.min = v->getMinimum();
  out.max = v->getMaximum();
  out.enabled = v->isEnabled();
  out.clamp = v->isLockValueInRange();
  for (std::size_t i = 0; i < v->numberOfTerms(); ++i) out.terms.push_back(FlTerm(v->getTerm(i)));
  return out;
}

inline Expression FlExpression(const fl::Expression* e, const fl::Engine& engine) {
  Expression out;
  if (e->type() == fl::Expression::Operator) {
    const auto* op = static_cast<const fl::Operator*>(e);
    out.kind = op->name == "and" ? Expression::Kind::kAnd : Expression::Kind::kOr;
    out.children.push_back(FlExpression(op->left, engine));
    out.children.push_back(FlExpression(op->right, engine));
    return out;
  }
  const auto* p = static_cast<const fl::Proposition*>(e);
  out.kind = Expression::Kind::kProposition;
  for (const fl::Hedge* h : p->hedges) out.hedges.push_back(FlHedge(h->name()));
  bool output = engine.hasOutputVariable(p->variable->getName());
  out.variable.output = output;
  const fl::Variable* v = p->variable;
  for (std::size_t i = 0;
       i < (output ? engine.numberOfOutputVariables() : engine.numberOfInputVariables()); ++i) {
    const fl::Variable* c = output ? static_cast<const fl::Variable*>(engine.getOutputVariable(i))
                                   : static_cast<const fl::Variable*>(engine.getInputVariable(i));
    if (c == v) out.variable.index = static_cast<int>(i);
  }
  out.term = -1;
  if (p->term) {
    for (std::size_t i = 0; i < v->numberOfTerms(); ++i)
      if (v->getTerm(i) == p->term) out.term = static_cast<int>(i);
  }
  return out;
}

// One system from a loaded fuzzylite engine.
inline System FlSystem(const fl::Engine& engine) {
  System s;
  s.name = engine.getName();
  for (std::size_t i = 0; i < engine.numberOfInputVariables(); ++i)
    s.inputs.push_back(FlVariable(engine.getInputVariable(i)));
  for (std::size_t i = 0; i < engine.numberOfOutputVariables(); ++i) {
    const fl::OutputVariable* o = engine.getOutputVariable(i);
    Variable v = FlVariable(o);
    v.aggregation = FlSNorm(o->fuzzyOutput()->getAggregation());
    v.default_value = o->getDefaultValue();
    v.lock_previous = o->isLockPreviousValue();
    const fl::Defuzzifier* d = o->getDefuzzifier();
    std::string c = d ? d->className() : "";
    if (c == "Centroid")
      v.defuzzifier.type = DefuzzifierType::kCentroid;
    else if (c == "Bisector")
      v.defuzzifier.type = DefuzzifierType::kBisector;
    else if (c == "MeanOfMaximum")
      v.defuzzifier.type = DefuzzifierType::kMeanOfMaximum;
    else if (c == "SmallestOfMaximum")
      v.defuzzifier.type = DefuzzifierType::kSmallestOfMaximum;
    else if (c == "LargestOfMaximum")
      v.defuzzifier.type = DefuzzifierType::kLargestOfMaximum;
    else if (c == "WeightedAverage")
      v.defuzzifier.type = DefuzzifierType::kWeightedAverage;
    else if (c == "WeightedSum")
      v.defuzzifier.type = DefuzzifierType::kWeightedSum;
    else
      throw std::runtime_error("unknown defuzzifier " + c);
    if (const auto* id = dynamic_cast<const fl::IntegralDefuzzifier*>(d))
      v.defuzzifier.resolution = id->getResolution();
    if (const auto* wd = dynamic_cast<const fl::WeightedDefuzzifier*>(d)) {
      v.defuzzifier.weighted =
          wd->getType() == fl::WeightedDefuzzifier::TakagiSugeno ? WeightedType::kTakagiSugeno
          : wd->getType() == fl::WeightedDefuzzifier::Tsukamoto  ? WeightedType::kTsukamoto
                                                                 : WeightedType::kAutomatic;
    }
    s.outputs.push_back(v);
  }
  for (std::size_t b = 0; b < engine.numberOfRuleBlocks(); ++b) {
    const fl::RuleBlock* rb = engine.getRuleBlock(b);
    RuleBlock block;
    block.name = rb->getName();
    block.enabled = rb->isEnabled();
    block.conjunction = FlTNorm(rb->getConjunction());
    block.disjunction = FlSNorm(rb->getDisjunction());
    block.implication = FlTNorm(rb->getImplication());
    for (std::size_t r = 0; r < rb->numberOfRules(); ++r) {
      const fl::Rule* rule = rb->getRule(r);
      if (!rule->isLoaded()) throw std::runtime_error("rule not loaded: " + rule->getText());
      Rule out;
      out.text = rule->getText();
      out.weight = rule->getWeight();
      out.antecedent = FlExpression(rule->getAntecedent()->getExpression(), engine);
      for (const fl::Proposition* p : rule->getConsequent()->conclusions()) {
        Consequent c;
        for (std::size_t i = 0; i < engine.numberOfOutputVariables(); ++i)
          if (engine.getOutputVariable(i) == p->variable) c.output = static_cast<int>(i);
        const fl::Variable* v = p->variable;
        for (std::size_t i = 0; i < v->numberOfTerms(); ++i)
          if (v->getTerm(i) == p->term) c.term = static_cast<int>(i);
        for (const fl::Hedge* h : p->hedges) c.hedges.push_back(FlHedge(h->name()));
        out.consequents.push_back(c);
      }
      block.rules.push_back(std::move(out));
    }
    s.blocks.push_back(std::move(block));
  }
  return s;
}

inline std::unique_ptr<fl::Engine> LoadFll(const std::string& path) {
  fl::FllImporter importer;
  return std::unique_ptr<fl::Engine>(importer.fromFile(path));
}

// Evaluates the fuzzylite engine on one row.
inline void FlEvaluate(fl::Engine& engine, const double* in, double* out) {
  for (std::size_t i = 0; i < engine.numberOfInputVariables(); ++i)
    engine.getInputVariable(i)->setValue(in[i]);
  engine.process();
  for (std::size_t i = 0; i < engine.numberOfOutputVariables(); ++i)
    out[i] = engine.getOutputVariable(i)->getValue();
}

}  // namespace terrafis::fis::testing
