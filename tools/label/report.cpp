// Agreement statistics and the text and JSON forms of the labelling report.
#include "report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <numeric>

namespace terrafis::label {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Ranks 1..n, ties sharing their average rank.
std::vector<double> Ranks(const std::vector<double>& values) {
  std::vector<std::size_t> order(values.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&values](std::size_t a, std::size_t b) { return values[a] < values[b]; });
  std::vector<double> ranks(values.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && values[order[j + 1]] == values[order[i]]) ++j;
    const double rank = (static_cast<double>(i) + static_cast<double>(j)) / 2.0 + 1.0;
    for (std::size_t k = i; k <= j; ++k) ranks[order[k]] = rank;
    i = j + 1;
  }
  return ranks;
}

double Pearson(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = x.size();
  if (n < 2) return kNaN;
  const double mx = std::accumulate(x.begin(), x.end(), 0.0) / n;
  const double my = std::accumulate(y.begin(), y.end(), 0.0) / n;
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  if (sxx == 0 || syy == 0) return kNaN;
  return sxy / std::sqrt(sxx * syy);
}

// Quadratic-weighted kappa over the 21 half-point categories of 0..10 (ratings are rounded to
// the nearest half point; the fuzzy output is continuous).
double WeightedKappa(const std::vector<double>& a, const std::vector<double>& b) {
  constexpr int kCategories = 21;
  const std::size_t n = a.size();
  if (n == 0) return kNaN;
  auto category = [](double r) {
    return std::clamp(static_cast<int>(std::lround(r * 2.0)), 0, kCategories - 1);
  };
  std::vector<double> observed(kCategories * kCategories, 0.0), hist_a(kCategories, 0.0),
      hist_b(kCategories, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const int ca = category(a[i]), cb = category(b[i]);
    observed[ca * kCategories + cb] += 1;
    hist_a[ca] += 1;
    hist_b[cb] += 1;
  }
  double disagreement = 0, expected = 0;
  for (int i = 0; i < kCategories; ++i) {
    for (int j = 0; j < kCategories; ++j) {
      const double w = static_cast<double>((i - j) * (i - j));
      disagreement += w * observed[i * kCategories + j];
      expected += w * hist_a[i] * hist_b[j] / static_cast<double>(n);
    }
  }
  if (expected == 0) return kNaN;
  return 1.0 - disagreement / expected;
}

nlohmann::json Number(const std::optional<double>& v) {
  return v && std::isfinite(*v) ? nlohmann::json(*v) : nlohmann::json(nullptr);
}
nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; }

nlohmann::json AgreementJson(const Agreement& a) {
  return {{"samples", a.samples},
          {"mean_abs_diff", Number(a.mean_abs_diff)},
          {"spearman", Number(a.spearman)},
          {"weighted_kappa", Number(a.kappa)}};
}

std::string Cell(const std::optional<double>& v) {
  return v ? fmt::format("{:.1f}", *v) : std::string("-");
}
std::string Stat(double v, int decimals = 2) {
  return std::isfinite(v) ? fmt::format("{:.{}f}", v, decimals) : std::string("-");
}
std::string AgreementText(const Agreement& a) {
  return fmt::format("n {:2}  mean |diff| {:>5}  Spearman {:>5}  weighted kappa {:>5}", a.samples,
                     Stat(a.mean_abs_diff), Stat(a.spearman), Stat(a.kappa));
}

// NaN when no sample has both (a PI of 0 would read as perfect agreement).
double SquaredErrorSum(const std::vector<SampleRow>& rows, bool raw) {
  double sum = 0;
  int count = 0;
  for (const auto& row : rows) {
    const auto& human = raw ? row.raw : row.processed;
    if (human && row.fuzzy) {
      sum += (*row.fuzzy - *human) * (*row.fuzzy - *human);
      ++count;
    }
  }
  return count > 0 ? sum : kNaN;
}

}  // namespace

Agreement Agree(const std::vector<std::optional<double>>& a,
                const std::vector<std::optional<double>>& b) {
  std::vector<double> x, y;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) {
    if (a[i] && b[i]) {
      x.push_back(*a[i]);
      y.push_back(*b[i]);
    }
  }
  Agreement result;
  result.samples = static_cast<int>(x.size());
  if (x.empty()) {
    result.mean_abs_diff = result.spearman = result.kappa = kNaN;
    return result;
  }
  double abs_sum = 0;
  for (std::size_t i = 0; i < x.size(); ++i) abs_sum += std::abs(x[i] - y[i]);
  result.mean_abs_diff = abs_sum / static_cast<double>(x.size());
  result.spearman = Pearson(Ranks(x), Ranks(y));
  result.kappa = WeightedKappa(x, y);
  return result;
}

LabelReport BuildReport(const Table& table, const std::map<std::string, double>& fuzzy,
                        const std::string& fuzzy_source) {
  LabelReport report;
  report.fuzzy_source = fuzzy_source;
  const std::vector<RaterRatings> raw = RatingsOf(table, Phase::kRaw);
  const std::vector<RaterRatings> processed = RatingsOf(table, Phase::kProcessed);
  const std::size_t n = table.rows.size();
  const std::vector<std::optional<double>> none(n);
  const auto& raw_primary = raw.empty() ? none : raw.front().ratings;
  const auto& processed_primary = processed.empty() ? none : processed.front().ratings;
  if (!raw.empty()) report.raw_rater = raw.front().rater;
  if (!processed.empty()) report.processed_rater = processed.front().rater;

  const int id_col = table.Find("id");
  std::vector<std::optional<double>> fuzzy_values(n);
  for (std::size_t r = 0; r < n; ++r) {
    SampleRow row;
    row.id = id_col >= 0 ? table.rows[r][id_col] : std::to_string(r + 1);
    row.raw = raw_primary[r];
    row.processed = processed_primary[r];
    if (auto it = fuzzy.find(row.id); it != fuzzy.end() && std::isfinite(it->second)) {
      row.fuzzy = it->second;
    }
    fuzzy_values[r] = row.fuzzy;
    // The paper's reading of the comparison: a rating that moves between the raw and the
    // processed image means the processed image (what the system sees) lacks what the expert
    // used; a processed rating far from the system's output with the same information means the
    // rules (the logic) differ from the expert's.
    if (row.raw && row.processed && std::abs(*row.raw - *row.processed) >= kFlagPoints) {
      row.flag = "observability: raw and processed ratings differ by " +
                 fmt::format("{:.1f}", std::abs(*row.raw - *row.processed));
    } else if (row.processed && row.fuzzy && std::abs(*row.processed - *row.fuzzy) >= kFlagPoints) {
      row.flag = "logic: the fuzzy output differs from the processed rating by " +
                 fmt::format("{:.1f}", std::abs(*row.processed - *row.fuzzy));
    }
    report.samples.push_back(std::move(row));
  }
  report.raw_vs_processed = Agree(raw_primary, processed_primary);
  report.raw_vs_fuzzy = Agree(raw_primary, fuzzy_values);
  report.processed_vs_fuzzy = Agree(processed_primary, fuzzy_values);
  report.raw_fuzzy_pi = SquaredErrorSum(report.samples, true);
  report.processed_fuzzy_pi = SquaredErrorSum(report.samples, false);
  for (const auto* phase_raters : {&raw, &processed}) {
    const Phase phase = phase_raters == &raw ? Phase::kRaw : Phase::kProcessed;
    for (std::size_t i = 0; i < phase_raters->size(); ++i) {
      for (std::size_t j = i + 1; j < phase_raters->size(); ++j) {
        report.raters.push_back({phase, (*phase_raters)[i].rater, (*phase_raters)[j].rater,
                                 Agree((*phase_raters)[i].ratings, (*phase_raters)[j].ratings)});
      }
    }
  }
  return report;
}

std::string ReportText(const LabelReport& report) {
  std::string out;
  out += fmt::format("raw ratings by {}, processed ratings by {}; fuzzy output: {}\n\n",
                     report.raw_rater.empty() ? "nobody" : report.raw_rater,
                     report.processed_rater.empty() ? "nobody" : report.processed_rater,
                     report.fuzzy_source);
  out += fmt::format("{:<12} {:>5} {:>9} {:>6}  {}\n", "id", "raw", "processed", "fuzzy", "flag");
  for (const auto& row : report.samples) {
    out += fmt::format("{:<12} {:>5} {:>9} {:>6}  {}\n", row.id, Cell(row.raw), Cell(row.processed),
                       Cell(row.fuzzy), row.flag);
  }
  out += "\n";
  out += "raw vs processed   " + AgreementText(report.raw_vs_processed) + "\n";
  out += "raw vs fuzzy       " + AgreementText(report.raw_vs_fuzzy) +
         fmt::format("  PI {}\n", Stat(report.raw_fuzzy_pi));
  out += "processed vs fuzzy " + AgreementText(report.processed_vs_fuzzy) +
         fmt::format("  PI {}\n", Stat(report.processed_fuzzy_pi));
  if (report.raters.empty()) {
    out += "inter-rater agreement: one rater per phase so far\n";
  } else {
    out += "inter-rater agreement:\n";
    for (const auto& pair : report.raters) {
      out += fmt::format("  {:<9} {} vs {}: {}\n", ToString(pair.phase), pair.a, pair.b,
                         AgreementText(pair.agreement));
    }
  }
  return out;
}

std::string ReportJson(const LabelReport& report) {
  nlohmann::json samples = nlohmann::json::array();
  for (const auto& row : report.samples) {
    samples.push_back({{"id", row.id},
                       {"raw", Number(row.raw)},
                       {"processed", Number(row.processed)},
                       {"fuzzy", Number(row.fuzzy)},
                       {"flag", row.flag}});
  }
  nlohmann::json raters = nlohmann::json::array();
  for (const auto& pair : report.raters) {
    raters.push_back({{"phase", ToString(pair.phase)},
                      {"a", pair.a},
                      {"b", pair.b},
                      {"agreement", AgreementJson(pair.agreement)}});
  }
  nlohmann::json json = {{"raw_rater", report.raw_rater},
                         {"processed_rater", report.processed_rater},
                         {"fuzzy_source", report.fuzzy_source},
                         {"samples", samples},
                         {"raw_vs_processed", AgreementJson(report.raw_vs_processed)},
                         {"raw_vs_fuzzy", AgreementJson(report.raw_vs_fuzzy)},
                         {"processed_vs_fuzzy", AgreementJson(report.processed_vs_fuzzy)},
                         {"raw_fuzzy_pi", Number(report.raw_fuzzy_pi)},
                         {"processed_fuzzy_pi", Number(report.processed_fuzzy_pi)},
                         {"raters", raters},
                         {"flag_points", kFlagPoints}};
  return json.dump(1);
}

}  // namespace terrafis::label
