// Internal: the tuner's objective, PI = sum (FC - HC)^2 over a labelled set, evaluated through the
// compiled program of the model with the box point's parameters applied.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "terrafis/fis/gradient.h"
#include "terrafis/fis/model.h"
#include "terrafis/fis/program.h"
#include "terrafis/tuner/labeled_set.h"
#include "terrafis/tuner/parameter_space.h"

namespace terrafis::tuner::detail {

class Objective {
 public:
  // `rows` are sample indices of `set` that have a label for `label_raw` (true) or processed.
  // Returns false and sets `error` when the model does not compile, the output does not exist, or
  // the set lacks a column for one of the model's inputs.
  bool Init(const fis::Model& model, const ParameterSpace* space, const LabeledSet& set,
            const std::vector<int>& rows, bool label_raw, const std::string& output,
            double nan_penalty, std::string* error);

  // PI of the working model with box point `u` applied (u == nullptr: the model as it is).
  // `fc` (if given) receives each row's rating on the 0..10 scale (NaN when the output was NaN).
  double AtBox(const double* u, std::vector<double>* fc = nullptr);
  // Adds weight * |u - center|^2 to AtBox() and AtBoxWithGradient() (not to AtModel()).
  void SetPrior(double weight, std::vector<double> center);
  // Prepares AtBoxWithGradient(): false (and why) when the system has no derivative with respect
  // to the tuned parameters (terrafis/fis/gradient.h says what has none).
  bool EnableGradient(std::string* why);
  // PI at box point `u` and its exact gradient dPI/du in grad[dimension] (NaN samples count their
  // penalty and add nothing to the gradient). Needs EnableGradient().
  double AtBoxWithGradient(const double* u, double* grad);
  // PI of `model` (same structure) as given.
  double AtModel(const fis::Model& model, std::vector<double>* fc = nullptr);
  // PI restricted to the rows selected by `mask` (size rows()), from the last `fc` computed.
  double PartialPi(const std::vector<double>& fc, const std::vector<bool>& mask) const;

  std::size_t rows() const { return labels_.size(); }
  const std::vector<double>& labels() const { return labels_; }
  fis::Model& working_model() { return working_; }
  long evaluations() const { return evaluations_; }
  double output_min() const { return output_min_; }
  double output_max() const { return output_max_; }

 private:
  double Run(const fis::Model& model, std::vector<double>* fc);

  fis::Model working_;
  // The compiled working model, owned by this objective alone: each evaluation only swaps in the
  // new term parameters (fis::UpdateTermParameters), which costs a fraction of a Compile().
  fis::Program program_;
  std::optional<fis::Scratch> scratch_;
  const ParameterSpace* space_ = nullptr;
  std::vector<double> inputs_;  // rows x num_inputs, row-major, in the program's input order
  std::vector<double> labels_;
  std::vector<double> outputs_;
  std::vector<double> fc_;
  std::size_t num_inputs_ = 0, num_outputs_ = 0;
  int output_index_ = -1;
  double output_min_ = 0.0, output_max_ = 10.0;
  double nan_penalty_ = 100.0;
  long evaluations_ = 0;

  // Gradients: the differentiator's parameters are the free parameters of the tuned terms, term
  // after term, each term's in parameter order starting at `first_column`.
  double prior_weight_ = 0.0;
  std::vector<double> prior_center_;
  double Prior(const double* u, double* grad) const;

  std::vector<int> first_column_;  // per tuned term
  fis::Differentiator differentiator_;
  std::vector<double> jacobian_, row_outputs_, dpi_dparameter_;
};

}  // namespace terrafis::tuner::detail
