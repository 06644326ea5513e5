// The tuner's objective (see objective.h).
#include "objective.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "terrafis/fis/program.h"
#include "terrafis/fis/term_types.h"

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
  if (u == nullptr) return Run(working_, fc);
  space_->Apply(u, &working_);
  return Run(working_, fc) + Prior(u, nullptr);
}

void Objective::SetPrior(double weight, std::vector<double> center) {
  prior_weight_ = weight;
  prior_center_ = std::move(center);
}

double Objective::Prior(const double* u, double* grad) const {
  if (!(prior_weight_ > 0.0)) return 0.0;
  double sum = 0.0;
  for (std::size_t i = 0; i < prior_center_.size(); ++i) {
    const double d = u[i] - prior_center_[i];
    sum += d * d;
    if (grad != nullptr) grad[i] += 2.0 * prior_weight_ * d;
  }
  return prior_weight_ * sum;
}

bool Objective::EnableGradient(std::string* why) {
  std::vector<fis::ParameterRef> refs;
  first_column_.clear();
  for (const TunedTerm& t : space_->terms()) {
    first_column_.push_back(static_cast<int>(refs.size()));
    for (std::size_t i = 0; i < t.box_index.size(); ++i) {
      if (t.box_index[i] >= 0) {
        refs.push_back({t.system, t.output, t.variable, t.term, static_cast<int>(i)});
      }
    }
  }
  if (!fis::Differentiator::Build(working_, refs, &differentiator_, why)) return false;
  jacobian_.assign(differentiator_.num_outputs() * refs.size(), 0.0);
  row_outputs_.assign(differentiator_.num_outputs(), 0.0);
  dpi_dparameter_.assign(refs.size(), 0.0);
  return true;
}

double Objective::AtBoxWithGradient(const double* u, double* grad) {
  space_->Apply(u, &working_);
  differentiator_.SetParameters(working_);
  ++evaluations_;
  const std::size_t n = labels_.size();
  const std::size_t parameters = dpi_dparameter_.size();
  std::fill(dpi_dparameter_.begin(), dpi_dparameter_.end(), 0.0);
  const double scale = (kLabelMax - kLabelMin) / (output_max_ - output_min_);
  double pi = 0.0;
  for (std::size_t r = 0; r < n; ++r) {
    differentiator_.Evaluate(inputs_.data() + r * num_inputs_, row_outputs_.data(),
                             jacobian_.data());
    const double rating = kLabelMin + (row_outputs_[output_index_] - output_min_) * scale;
    fc_[r] = rating;
    if (std::isnan(rating)) {
      pi += nan_penalty_;
      continue;
    }
    const double e = rating - labels_[r];
    pi += e * e;
    const double* row = jacobian_.data() + static_cast<std::size_t>(output_index_) * parameters;
    for (std::size_t j = 0; j < parameters; ++j) dpi_dparameter_[j] += 2.0 * e * scale * row[j];
  }
  // Through the box map (parameter_space.h): an ordered term's k-th free parameter is the k-th
  // smallest of its free positions min + u R, so it moves with the coordinate that holds it, at
  // rate R; a spread moves at the rate of its width interval.
  std::fill(grad, grad + space_->dimension(), 0.0);
  const auto& terms = space_->terms();
  for (std::size_t ti = 0; ti < terms.size(); ++ti) {
    const TunedTerm& t = terms[ti];
    const int first = first_column_[ti];
    const double range = t.max - t.min;
    if (fis::TermTypeOf(t.type).ordered) {
      std::vector<std::pair<double, int>> free;  // (position, coordinate), sorted as Apply() does
      for (int b : t.box_index) {
        if (b >= 0) free.emplace_back(std::clamp(u[b], 0.0, 1.0), b);
      }
      std::stable_sort(free.begin(), free.end(),
                       [](const auto& a, const auto& b) { return a.first < b.first; });
      for (std::size_t k = 0; k < free.size(); ++k) {
        const int b = free[k].second;
        const bool inside = u[b] >= 0.0 && u[b] <= 1.0;
        grad[b] += inside ? dpi_dparameter_[first + k] * range : 0.0;
      }
    } else if (!t.coefficient_min.empty()) {  // consequent numbers, each in its interval
      int column = first;
      for (std::size_t i = 0; i < t.box_index.size(); ++i) {
        const int b = t.box_index[i];
        if (b < 0) continue;
        const bool inside = u[b] >= 0.0 && u[b] <= 1.0;
        grad[b] +=
            inside ? dpi_dparameter_[column] * (t.coefficient_max[i] - t.coefficient_min[i]) : 0.0;
        ++column;
      }
    } else {  // centre and spread
      int column = first;
      if (t.box_index[0] >= 0) grad[t.box_index[0]] += dpi_dparameter_[column++] * range;
      if (t.box_index[1] >= 0) {
        grad[t.box_index[1]] += dpi_dparameter_[column] * (t.spread_max - t.spread_min);
      }
    }
  }
  return pi + Prior(u, grad);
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
