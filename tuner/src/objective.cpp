// The tuner's objective (see objective.h).
#include "objective.h"

#include <cmath>
#include <limits>

#include "terrafis/fis/program.h"

namespace terrafis::tuner::detail {

bool Objective::Init(const fis::Model& model, const ParameterSpace* space, const LabeledSet& set,
                     const std::vector<int>& rows, bool label_raw, const std::string& output,
                     double nan_penalty, std::string* error) {
  working_ = model;
  space_ = space;
  nan_penalty_ = nan_penalty;
  fis::CompileResult compiled = fis::Compile(working_);
  if (!compiled.ok) {
    *error = "the system does not compile";
    if (!compiled.diagnostics.empty()) *error += ": " + compiled.diagnostics.front().Header();
    return false;
  }
  program_ = compiled.program;
  scratch_.emplace(program_);
  const fis::Program& program = program_;
  num_inputs_ = program.num_inputs();
  num_outputs_ = program.num_outputs();
  output_index_ = program.FindOutput(output);
  if (output_index_ < 0) {
    *error = "the system has no output '" + output + "'";
    return false;
  }
  output_min_ = program.outputs()[output_index_].min;
  output_max_ = program.outputs()[output_index_].max;
  std::vector<int> column(num_inputs_, -1);
  for (std::size_t i = 0; i < num_inputs_; ++i) {
    column[i] = set.FindFeature(program.inputs()[i].name);
    if (column[i] < 0) {
      *error = "the labelled set has no column for input '" + program.inputs()[i].name + "'";
      return false;
    }
  }
  inputs_.clear();
  labels_.clear();
  for (int r : rows) {
    const Sample& sample = set.samples[r];
    for (std::size_t i = 0; i < num_inputs_; ++i) inputs_.push_back(sample.features[column[i]]);
    labels_.push_back(label_raw ? sample.label_raw : sample.label_processed);
  }
  outputs_.assign(labels_.size() * num_outputs_, 0.0);
  fc_.assign(labels_.size(), 0.0);
  return true;
}

double Objective::Run(const fis::Model& model, std::vector<double>* fc) {
  ++evaluations_;
  const std::size_t n = labels_.size();
  if (!fis::UpdateTermParameters(program_, model)) {
    // Not a parameter change the program can take in place: compile the model afresh.
    fis::CompileResult compiled = fis::Compile(model);
    if (!compiled.ok) {
      // Valid parameters always compile; should one not, every sample counts as failed.
      if (fc != nullptr) fc->assign(n, std::numeric_limits<double>::quiet_NaN());
      return nan_penalty_ * static_cast<double>(n);
    }
    program_ = std::move(compiled.program);
    scratch_.emplace(program_);
  }
  fis::EvaluateBatch(program_, inputs_.data(), n, outputs_.data(), *scratch_, nullptr);
  const double scale = (kLabelMax - kLabelMin) / (output_max_ - output_min_);
  double pi = 0.0;
  for (std::size_t r = 0; r < n; ++r) {
    const double y = outputs_[r * num_outputs_ + output_index_];
    const double rating = kLabelMin + (y - output_min_) * scale;
    fc_[r] = rating;
    if (std::isnan(rating)) {
      pi += nan_penalty_;
    } else {
      const double e = rating - labels_[r];
      pi += e * e;
    }
  }
  if (fc != nullptr) *fc = fc_;
  return pi;
}

double Objective::AtBox(const double* u, std::vector<double>* fc) {
  if (u != nullptr) space_->Apply(u, &working_);
  return Run(working_, fc);
}

double Objective::AtModel(const fis::Model& model, std::vector<double>* fc) {
  return Run(model, fc);
}

double Objective::PartialPi(const std::vector<double>& fc, const std::vector<bool>& mask) const {
  double pi = 0.0;
  for (std::size_t r = 0; r < fc.size(); ++r) {
    if (!mask[r]) continue;
    if (std::isnan(fc[r])) {
      pi += nan_penalty_;
    } else {
      const double e = fc[r] - labels_[r];
      pi += e * e;
    }
  }
  return pi;
}

}  // namespace terrafis::tuner::detail
