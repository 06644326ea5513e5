// Systems from clusters of the data (see learn.h): subtractive clustering (Chiu 1994) to a
// Takagi–Sugeno system with least-squares linear consequents, and fuzzy c-means (Bezdek 1981) to
// a Mamdani system. Both cluster in the joint input-output space, each variable scaled to [0, 1]
// by the range it spans in the data, and write one rule per cluster, ordered by the cluster's
// output centre so that the rules read from low to high.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <random>

#include "learn_internal.h"
#include "terrafis/fis/model.h"
#include "terrafis/tuner/learn.h"

namespace terrafis::tuner {
namespace {

using detail::Number;
using detail::VariableText;

// The data scaled to [0, 1] per variable: rows of k inputs then the output.
std::vector<std::vector<double>> Scaled(const LearnData& data, const std::vector<double>& lo,
                                        const std::vector<double>& hi) {
  const std::size_t k = data.input_names.size();
  std::vector<std::vector<double>> z(data.inputs.size(), std::vector<double>(k + 1));
  for (std::size_t i = 0; i < data.inputs.size(); ++i) {
    for (std::size_t v = 0; v <= k; ++v) {
      const double x = v < k ? data.inputs[i][v] : data.targets[i];
      z[i][v] = (x - lo[v]) / (hi[v] - lo[v]);
    }
  }
  return z;
}

double SquaredDistance(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0.0;
  for (std::size_t v = 0; v < a.size(); ++v) d += (a[v] - b[v]) * (a[v] - b[v]);
  return d;
}

// Cluster indices in order of their output centre (the last coordinate).
std::vector<int> ByOutput(const std::vector<std::vector<double>>& centres) {
  std::vector<int> order(centres.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return centres[a].back() < centres[b].back(); });
  return order;
}

std::string ClusterName(int c) {
  std::string name = "C";  // appended piecewise: `"C" + string&&` trips GCC 12's -Wrestrict
  name += std::to_string(c + 1);
  return name;
}

// "if a is C1 and b is C1 then y is C1", one per cluster.
std::string ClusterRules(const LearnData& data, int clusters) {
  std::string text = "  rules {\n";
  for (int c = 0; c < clusters; ++c) {
    text += "    if";
    for (std::size_t v = 0; v < data.input_names.size(); ++v) {
      text += v == 0 ? " " : " and ";
      text += data.input_names[v] + " is " + ClusterName(c);
    }
    text += " then " + data.output_name + " is " + ClusterName(c) + "\n";
  }
  return text + "  }\n";
}

// Six significant digits, so that the written file reads well (the RMSE reported is the written
// file's).
double Readable(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", x);
  return std::strtod(text, nullptr);
}

fis::Term Gaussian(int c, double mean, double sigma) {
  fis::Term t;
  t.name = ClusterName(c);
  t.type = fis::TermType::kGaussian;
  t.params = {Readable(mean), Readable(sigma)};
  return t;
}

// The options and the data checked, and the data's ranges (detail::CheckLearnData).
bool Prepare(const LearnData& data, const ClusterLearnOptions& options, std::vector<double>* lo,
             std::vector<double>* hi, std::string* error) {
  std::string why;
  if (!options.IsValid(&why)) {
    if (error) *error = why;
    return false;
  }
  return detail::CheckLearnData(data, 1, 1, "clusters", lo, hi, error);
}

}  // namespace

bool ClusterLearnOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& message) {
    if (why) *why = message;
    return false;
  };
  if (!(radius > 0.0 && radius <= 1.0)) {
    return fail("the cluster radius is a fraction of each variable's range, in (0, 1]");
  }
  if (clusters < 2) return fail("fuzzy c-means needs at least 2 clusters");
  if (!(exponent > 1.0) || !std::isfinite(exponent)) {
    return fail("the fuzzy c-means exponent must be a number > 1");
  }
  if (!detail::IsRulesName(system_name)) {
    return fail("system name '" + system_name + "' is not a .rules name");
  }
  return true;
}

std::string ClusterLearnSummary::BriefReport() const {
  std::string out = std::to_string(samples) + " samples, " + std::to_string(clusters) +
                    " clusters (one rule each)";
  if (iterations > 0) out += " after " + std::to_string(iterations) + " iterations";
  return out + ", RMSE on the data " + Number(std::round(training_rmse * 1e4) / 1e4);
}

bool LearnSubtractiveClustering(const LearnData& data, const ClusterLearnOptions& options,
                                std::string* rules_text, ClusterLearnSummary* summary,
                                std::string* error) {
  std::vector<double> lo, hi;
  if (!Prepare(data, options, &lo, &hi, error)) return false;
  const std::size_t k = data.input_names.size();
  const std::size_t n = data.inputs.size();
  const std::vector<std::vector<double>> z = Scaled(data, lo, hi);

  // Chiu's potentials: each point's density of neighbours within the radius r_a; each accepted
  // centre lowers its neighbourhood's (radius r_b = 1.5 r_a), and the next centre is the highest
  // potential left, accepted above half the first's, refused below 0.15 of it, and in between
  // when far enough from the centres so far (MATLAB's subclust has the same criteria).
  const double ra = options.radius, rb = 1.5 * options.radius;
  const double alpha = 4.0 / (ra * ra), beta = 4.0 / (rb * rb);
  std::vector<double> potential(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j)
      potential[i] += std::exp(-alpha * SquaredDistance(z[i], z[j]));
  }
  std::vector<std::vector<double>> centres;
  double first = 0.0;
  while (centres.size() < n) {
    const std::size_t best = static_cast<std::size_t>(
        std::max_element(potential.begin(), potential.end()) - potential.begin());
    const double p = potential[best];
    bool accept = false;
    if (centres.empty()) {
      first = p;
      accept = true;
    } else if (p > 0.5 * first) {
      accept = true;
    } else if (p < 0.15 * first) {
      break;
    } else {
      double nearest = INFINITY;
      for (const auto& c : centres)
        nearest = std::min(nearest, std::sqrt(SquaredDistance(z[best], c)));
      if (nearest / ra + p / first >= 1.0) {
        accept = true;
      } else {
        potential[best] = 0.0;  // not a centre; try the next highest
        if (*std::max_element(potential.begin(), potential.end()) <= 0.0) break;
        continue;
      }
    }
    if (!accept) break;
    centres.push_back(z[best]);
    for (std::size_t i = 0; i < n; ++i) {
      potential[i] -= p * std::exp(-beta * SquaredDistance(z[i], z[best]));
    }
    potential[best] = 0.0;
  }
  const std::vector<int> order = ByOutput(centres);
  const int clusters = static_cast<int>(centres.size());

  // Input terms: a gaussian per cluster, centred on it, of width r_a times the range / sqrt(8)
  // (so that its degree is exp(-4 d^2 / r_a^2) as in the potentials).
  std::vector<std::vector<fis::Term>> terms(k);
  std::vector<double> sigma(k);
  for (std::size_t v = 0; v < k; ++v) {
    sigma[v] = ra * (hi[v] - lo[v]) / std::sqrt(8.0);
    for (int c = 0; c < clusters; ++c) {
      const double mean = lo[v] + centres[order[c]][v] * (hi[v] - lo[v]);
      terms[v].push_back(Gaussian(c, mean, sigma[v]));
    }
  }
  // Consequents by least squares: y ≈ Σ_c w̄_c(x) (a_c · x + b_c), w̄ the normalised firing.
  const int unknowns = clusters * static_cast<int>(k + 1);
  Eigen::MatrixXd a(static_cast<Eigen::Index>(n), unknowns);
  Eigen::VectorXd y(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<double> w(clusters, 1.0);
    double total = 0.0;
    for (int c = 0; c < clusters; ++c) {
      for (std::size_t v = 0; v < k; ++v) w[c] *= fis::Membership(terms[v][c], data.inputs[i][v]);
      total += w[c];
    }
    for (int c = 0; c < clusters; ++c) {
      const double wn = total > 0.0 ? w[c] / total : 0.0;
      for (std::size_t v = 0; v < k; ++v) {
        a(static_cast<Eigen::Index>(i), c * static_cast<int>(k + 1) + static_cast<int>(v)) =
            wn * data.inputs[i][v];
      }
      a(static_cast<Eigen::Index>(i), c * static_cast<int>(k + 1) + static_cast<int>(k)) = wn;
    }
    y(static_cast<Eigen::Index>(i)) = data.targets[i];
  }
  // Rank-revealing: more clusters than the data can fix leave the free coefficients at 0.
  const Eigen::VectorXd theta = a.completeOrthogonalDecomposition().solve(y);

  std::string text = "# Learned by `terrafis learn --method subtractive` from " +
                     std::to_string(n) + " samples: subtractive clustering (Chiu 1994, radius " +
                     Number(ra) +
                     "), one rule per cluster,\n# linear consequents by least squares.\n";
  text += "system " + options.system_name +
          " {\n  type tsk\n  and prod\n"
          "  defuzzifier weighted_average\n";
  for (std::size_t v = 0; v < k; ++v) {
    text += VariableText("input", data.input_names[v], lo[v], hi[v], terms[v]);
  }
  text += "  output " + data.output_name + " [" + Number(lo[k]) + ", " + Number(hi[k]) + "] {\n";
  for (int c = 0; c < clusters; ++c) {
    text += "    term " + ClusterName(c) + " linear";
    for (std::size_t v = 0; v <= k; ++v) {
      text += ' ';
      text += Number(Readable(theta(c * static_cast<int>(k + 1) + static_cast<int>(v))));
    }
    text += "\n";
  }
  text += "  }\n" + ClusterRules(data, clusters) + "}\n";
  ClusterLearnSummary s;
  s.samples = static_cast<int>(n);
  s.clusters = clusters;
  if (!detail::FinishLearned(text, options.system_name, data, rules_text, &s.training_rmse,
                             error)) {
    return false;
  }
  if (summary) *summary = s;
  return true;
}

bool LearnFuzzyCMeans(const LearnData& data, const ClusterLearnOptions& options,
                      std::string* rules_text, ClusterLearnSummary* summary, std::string* error) {
  std::vector<double> lo, hi;
  if (!Prepare(data, options, &lo, &hi, error)) return false;
  const std::size_t k = data.input_names.size();
  const std::size_t n = data.inputs.size();
  const int clusters = options.clusters;
  if (static_cast<std::size_t>(clusters) > n) {
    if (error) {
      *error =
          std::to_string(clusters) + " clusters are too many for " + std::to_string(n) + " samples";
    }
    return false;
  }
  const std::vector<std::vector<double>> z = Scaled(data, lo, hi);
  const double m = options.exponent;

  // Bezdek's alternating updates from random memberships (seeded): centres as the
  // membership^m-weighted means, memberships from the relative distances to the centres.
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<std::vector<double>> u(clusters, std::vector<double>(n));
  for (std::size_t i = 0; i < n; ++i) {
    double total = 0.0;
    for (int c = 0; c < clusters; ++c) total += u[c][i] = 0.1 + unit(rng);
    for (int c = 0; c < clusters; ++c) u[c][i] /= total;
  }
  std::vector<std::vector<double>> centres(clusters, std::vector<double>(k + 1, 0.0));
  int iterations = 0;
  constexpr int kMaxIterations = 500;
  constexpr double kTolerance = 1e-7;
  for (; iterations < kMaxIterations;) {
    ++iterations;
    for (int c = 0; c < clusters; ++c) {
      double weight = 0.0;
      std::fill(centres[c].begin(), centres[c].end(), 0.0);
      for (std::size_t i = 0; i < n; ++i) {
        const double w = std::pow(u[c][i], m);
        weight += w;
        for (std::size_t v = 0; v <= k; ++v) centres[c][v] += w * z[i][v];
      }
      for (double& x : centres[c]) x /= weight;
    }
    double change = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      std::vector<double> d(clusters);
      int at = -1;  // a centre on the point itself takes it whole
      for (int c = 0; c < clusters; ++c) {
        d[c] = std::sqrt(SquaredDistance(z[i], centres[c]));
        if (d[c] == 0.0) at = c;
      }
      for (int c = 0; c < clusters; ++c) {
        double value;
        if (at >= 0) {
          value = c == at ? 1.0 : 0.0;
        } else {
          double sum = 0.0;
          for (int l = 0; l < clusters; ++l) sum += std::pow(d[c] / d[l], 2.0 / (m - 1.0));
          value = 1.0 / sum;
        }
        change = std::max(change, std::abs(value - u[c][i]));
        u[c][i] = value;
      }
    }
    if (change < kTolerance) break;
  }
  const std::vector<int> order = ByOutput(centres);

  // Per cluster and variable: the centre and the membership^m-weighted spread around it, in the
  // variable's units (at least 1 % of its range).
  auto spread = [&](int c, std::size_t v) {
    double weight = 0.0, sum = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double w = std::pow(u[c][i], m);
      weight += w;
      sum += w * (z[i][v] - centres[c][v]) * (z[i][v] - centres[c][v]);
    }
    return std::max(0.01, std::sqrt(sum / weight)) * (hi[v] - lo[v]);
  };
  std::string text = "# Learned by `terrafis learn --method fcm` from " + std::to_string(n) +
                     " samples: fuzzy c-means (Bezdek 1981, " + std::to_string(clusters) +
                     " clusters, exponent " + Number(m) + "), one rule per cluster.\n";
  text += "system " + options.system_name +
          " {\n  and min\n  implication min\n  aggregation max\n  defuzzifier centroid exact\n";
  for (std::size_t v = 0; v < k; ++v) {
    std::vector<fis::Term> terms;
    for (int c = 0; c < clusters; ++c) {
      terms.push_back(
          Gaussian(c, lo[v] + centres[order[c]][v] * (hi[v] - lo[v]), spread(order[c], v)));
    }
    text += VariableText("input", data.input_names[v], lo[v], hi[v], terms);
  }
  // Output terms: triangles on the centres, reaching zero two spreads away (within the range).
  std::vector<fis::Term> out_terms;
  for (int c = 0; c < clusters; ++c) {
    const double centre = lo[k] + centres[order[c]][k] * (hi[k] - lo[k]);
    const double width = 2.0 * spread(order[c], k);
    fis::Term t;
    t.name = ClusterName(c);
    t.type = fis::TermType::kTriangle;
    t.params = {Readable(std::max(lo[k], centre - width)), Readable(centre),
                Readable(std::min(hi[k], centre + width))};
    out_terms.push_back(t);
  }
  text += VariableText("output", data.output_name, lo[k], hi[k], out_terms);
  text += ClusterRules(data, clusters) + "}\n";
  ClusterLearnSummary s;
  s.samples = static_cast<int>(n);
  s.clusters = clusters;
  s.iterations = iterations;
  if (!detail::FinishLearned(text, options.system_name, data, rules_text, &s.training_rmse,
                             error)) {
    return false;
  }
  if (summary) *summary = s;
  return true;
}

}  // namespace terrafis::tuner
