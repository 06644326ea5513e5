// The evaluator core shared by generated C/C++ headers and fis/runtime/terrafis_runtime.h.
//
// One C99 text (also valid C++17) walks flat constant tables: fuzzification, rule firing,
// aggregation and every defuzzifier. Keeping a single text for both deployment paths means the
// runtime loader and the generated headers cannot drift apart; a test checks that the checked-in
// runtime header carries exactly this text. The text is a template:
//   tfx_ / TFX_       replaced by the export prefix (so several exported systems can share a file),
//   @REAL@            the scalar type (double or float),
//   @if a|b … @endif  lines kept only when one of the named features is used (unused static
//                     functions would break -Werror builds, and dead code costs flash).
#include "export_internal.h"

namespace terrafis::fis::detail {

const char* const kExportCoreTemplate = R"TFX(/* ---- scalar type and constants ---- */
typedef @REAL@ tfx_real;
#define TFX_EPS TFX_K(1e-6)
#define TFX_ISNAN(x) ((x) != (x))

/* ---- flat tables (see the generator for their meaning) ---- */
typedef struct {
  int type;        /* TFX_T_* */
  int first_param; /* into params[] */
  int n_params;
  int tsk;         /* weighted defuzzifiers: 1 = value of the term (TSK), 0 = Tsukamoto inverse */
  tfx_real height;
} tfx_term;

typedef struct {
  tfx_real min, max;
  int slot;  /* where the value lives in the evaluation's value array */
  int clamp; /* 1: inputs are bounded before use, outputs after defuzzification */
  int first_term, n_terms;
  /* outputs only */
  int aggregation, defuzzifier, resolution;
  tfx_real default_value;
  int lock_previous;
  int first_nan_dep, n_nan_deps; /* slots whose NaN makes this output NaN (in code[]) */
  int first_act, n_act;          /* this output's region of the activation list */
} tfx_var;

typedef struct {
  int antecedent;       /* offset of its postfix program in code[] */
  int first_consequent; /* offset in code[] of (var, term, n_hedges, hedges...) records */
  int n_consequents;
  tfx_real weight;
} tfx_rule;

typedef struct {
  int conjunction, disjunction, implication;
  int first_rule, n_rules;
} tfx_block;

typedef struct {
  int first_input, n_inputs;
  int first_output, n_outputs;
  int first_block, n_blocks;
} tfx_system;

typedef struct {
  const tfx_real* params;
  const tfx_term* terms;
  const tfx_var* vars;
  const int* code;
  const tfx_rule* rules;
  const tfx_block* blocks;
  const tfx_system* systems;
  int n_systems, n_in, n_out, n_slots, n_acts, stack_size;
} tfx_program;

@term_enum
enum {
  TFX_N_NONE, TFX_N_MIN, TFX_N_PROD, TFX_N_BOUNDED_DIFFERENCE, TFX_N_DRASTIC_PRODUCT,
  TFX_N_EINSTEIN_PRODUCT, TFX_N_HAMACHER_PRODUCT, TFX_N_NILPOTENT_MIN
};
enum {
  TFX_S_NONE, TFX_S_MAX, TFX_S_PROBOR, TFX_S_BOUNDED_SUM, TFX_S_DRASTIC_SUM, TFX_S_EINSTEIN_SUM,
  TFX_S_HAMACHER_SUM, TFX_S_NILPOTENT_MAX, TFX_S_NORMALIZED_SUM, TFX_S_UNBOUNDED_SUM
};
enum {
  TFX_D_CENTROID, TFX_D_BISECTOR, TFX_D_MOM, TFX_D_SOM, TFX_D_LOM, TFX_D_WEIGHTED_AVERAGE,
  TFX_D_WEIGHTED_SUM
};
enum { TFX_H_NOT, TFX_H_VERY, TFX_H_SOMEWHAT, TFX_H_EXTREMELY, TFX_H_SELDOM, TFX_H_ANY };
enum { TFX_OP_END, TFX_OP_PROP, TFX_OP_ACT, TFX_OP_AND, TFX_OP_OR, TFX_OP_NOT };
enum { TFX_F_END, TFX_F_NUM, TFX_F_VAR, TFX_F_INPUT, TFX_F_X, TFX_F_FN1, TFX_F_FN2 };

/* ---- fuzzylite 6's tolerant comparisons and NaN-ignoring min/max ---- */
TFX_FN tfx_real tfx_abs(tfx_real x) { return x < TFX_K(0.0) ? -x : x; }
TFX_FN int tfx_eq(tfx_real a, tfx_real b) {
  return a == b || tfx_abs(a - b) < TFX_EPS || (TFX_ISNAN(a) && TFX_ISNAN(b));
}
TFX_FN int tfx_lt(tfx_real a, tfx_real b) { return !tfx_eq(a, b) && a < b; }
TFX_FN int tfx_gt(tfx_real a, tfx_real b) { return !tfx_eq(a, b) && a > b; }
TFX_FN int tfx_le(tfx_real a, tfx_real b) { return tfx_eq(a, b) || a < b; }
TFX_FN int tfx_ge(tfx_real a, tfx_real b) { return tfx_eq(a, b) || a > b; }
TFX_FN tfx_real tfx_min(tfx_real a, tfx_real b) {
  if (TFX_ISNAN(a)) return b;
  if (TFX_ISNAN(b)) return a;
  return a < b ? a : b;
}
TFX_FN tfx_real tfx_max(tfx_real a, tfx_real b) {
  if (TFX_ISNAN(a)) return b;
  if (TFX_ISNAN(b)) return a;
  return a > b ? a : b;
}
TFX_FN tfx_real tfx_bound(tfx_real x, tfx_real lo, tfx_real hi) {
  if (x > hi) return hi;
  if (x < lo) return lo;
  return x;
}
TFX_FN tfx_real tfx_scale(tfx_real x, tfx_real from_min, tfx_real from_max, tfx_real to_min,
                          tfx_real to_max) {
  return (to_max - to_min) / (from_max - from_min) * (x - from_min) + to_min;
}
/* fuzzylite's Trapezoid (the shoulders are trapezoids with infinite vertices) */
TFX_FN tfx_real tfx_trapezoid(tfx_real a, tfx_real b, tfx_real c, tfx_real d, tfx_real x) {
  if (tfx_lt(x, a) || tfx_gt(x, d)) return TFX_K(0.0);
  if (tfx_lt(x, b)) {
    if (a == -TFX_INF) return TFX_K(1.0);
    return tfx_min(TFX_K(1.0), (x - a) / (b - a));
  }
  if (tfx_le(x, c)) return TFX_K(1.0);
  if (tfx_lt(x, d)) {
    if (d == TFX_INF) return TFX_K(1.0);
    return (d - x) / (d - c);
  }
  if (d == TFX_INF) return TFX_K(1.0);
  return TFX_K(0.0);
}
@if s_shape|pi_shape
TFX_FN tfx_real tfx_sshape(tfx_real start, tfx_real end, tfx_real x) {
  tfx_real t;
  if (tfx_le(x, start)) return TFX_K(0.0);
  if (tfx_le(x, TFX_K(0.5) * (start + end))) {
    t = (x - start) / (end - start);
    return TFX_K(2.0) * t * t;
  }
  if (tfx_lt(x, end)) {
    t = (x - end) / (end - start);
    return TFX_K(1.0) - TFX_K(2.0) * t * t;
  }
  return TFX_K(1.0);
}
@endif
@if z_shape|pi_shape
TFX_FN tfx_real tfx_zshape(tfx_real start, tfx_real end, tfx_real x) {
  tfx_real t;
  if (tfx_le(x, start)) return TFX_K(1.0);
  if (tfx_le(x, TFX_K(0.5) * (start + end))) {
    t = (x - start) / (end - start);
    return TFX_K(1.0) - TFX_K(2.0) * t * t;
  }
  if (tfx_lt(x, end)) {
    t = (x - end) / (end - start);
    return TFX_K(2.0) * t * t;
  }
  return TFX_K(0.0);
}
@endif
@if discrete
/* Piecewise linear through (x_i, y_i), flat outside; fuzzylite's lower/upper-bound search. */
TFX_FN tfx_real tfx_discrete(const tfx_real* p, int n, tfx_real x) {
  int count = n / 2, lo, hi, mid, lower, upper;
  if (count == 0) return TFX_NAN;
  if (tfx_le(x, p[0])) return p[1];
  if (tfx_ge(x, p[2 * (count - 1)])) return p[2 * (count - 1) + 1];
  lo = 0;
  hi = count;
  while (lo < hi) {
    mid = (lo + hi) / 2;
    if (p[2 * mid] < x) lo = mid + 1;
    else hi = mid;
  }
  lower = lo;
  if (lower < count && tfx_eq(x, p[2 * lower])) return p[2 * lower + 1];
  lo = 0;
  hi = count;
  while (lo < hi) {
    mid = (lo + hi) / 2;
    if (!(x < p[2 * mid])) lo = mid + 1;
    else hi = mid;
  }
  upper = lo;
  if (lower == 0 || upper >= count) return TFX_NAN;
  return tfx_scale(x, p[2 * (lower - 1)], p[2 * upper], p[2 * (lower - 1) + 1], p[2 * upper + 1]);
}
@endif

@if function
TFX_FN tfx_real tfx_formula(const tfx_program* p, const int* f, tfx_real x, const tfx_real* slot);
@endif

/* ---- membership functions ---- */
TFX_FN tfx_real tfx_membership(const tfx_program* p, const tfx_term* t, tfx_real x,
                               const tfx_system* sys, const tfx_real* slot) {
  const tfx_real* q = p->params + t->first_param;
  tfx_real h = t->height;
@if linear
  int i;
  tfx_real sum;
@endif
@if @TERMS_USING_A_B@
  tfx_real a, b;
@endif
  (void)sys;
  (void)slot;
  (void)h;
  switch (t->type) {
@if constant
    case TFX_T_CONSTANT: return q[0];
@endif
@if linear
    case TFX_T_LINEAR:
      /* fuzzylite's Linear: the coefficients over the system's inputs as it sees them */
      sum = TFX_K(0.0);
      for (i = 0; i < sys->n_inputs && i < t->n_params; ++i) {
        const tfx_var* v = p->vars + sys->first_input + i;
        tfx_real value = slot[v->slot];
        if (v->clamp) value = tfx_bound(value, v->min, v->max);
        sum += q[i] * value;
      }
      if (t->n_params > sys->n_inputs) sum += q[t->n_params - 1];
      return sum;
@endif
@if function
    case TFX_T_FUNCTION:
      return tfx_formula(p, p->code + (int)q[0], x, slot);
@endif
    default: break;
  }
  if (TFX_ISNAN(x)) return TFX_NAN;
  switch (t->type) {
@term_membership_cases
    default: return TFX_NAN;
  }
}
)TFX"
                                        R"TFX(
/* ---- norms (fuzzylite 6) ---- */
TFX_FN tfx_real tfx_tnorm(int norm, tfx_real a, tfx_real b) {
  (void)a;
  (void)b;
  switch (norm) {
@if tnorm_min
    case TFX_N_MIN: return tfx_min(a, b);
@endif
@if tnorm_prod
    case TFX_N_PROD: return a * b;
@endif
@if tnorm_bounded_difference
    case TFX_N_BOUNDED_DIFFERENCE: return tfx_max(TFX_K(0.0), a + b - TFX_K(1.0));
@endif
@if tnorm_drastic_product
    case TFX_N_DRASTIC_PRODUCT:
      if (tfx_eq(tfx_max(a, b), TFX_K(1.0))) return tfx_min(a, b);
      return TFX_K(0.0);
@endif
@if tnorm_einstein_product
    case TFX_N_EINSTEIN_PRODUCT: return (a * b) / (TFX_K(2.0) - (a + b - a * b));
@endif
@if tnorm_hamacher_product
    case TFX_N_HAMACHER_PRODUCT:
      if (tfx_eq(a + b, TFX_K(0.0))) return TFX_K(0.0);
      return (a * b) / (a + b - a * b);
@endif
@if tnorm_nilpotent_min
    case TFX_N_NILPOTENT_MIN:
      if (a + b > TFX_K(1.0) && !tfx_eq(a + b, TFX_K(1.0))) return tfx_min(a, b);
      return TFX_K(0.0);
@endif
    default: return TFX_NAN;
  }
}

TFX_FN tfx_real tfx_snorm(int norm, tfx_real a, tfx_real b) {
  (void)a;
  (void)b;
  switch (norm) {
@if snorm_max
    case TFX_S_MAX: return tfx_max(a, b);
@endif
@if snorm_probor
    case TFX_S_PROBOR: return a + b - a * b;
@endif
@if snorm_bounded_sum
    case TFX_S_BOUNDED_SUM: return tfx_min(TFX_K(1.0), a + b);
@endif
@if snorm_drastic_sum
    case TFX_S_DRASTIC_SUM:
      if (tfx_eq(tfx_min(a, b), TFX_K(0.0))) return tfx_max(a, b);
      return TFX_K(1.0);
@endif
@if snorm_einstein_sum
    case TFX_S_EINSTEIN_SUM: return (a + b) / (TFX_K(1.0) + a * b);
@endif
@if snorm_hamacher_sum
    case TFX_S_HAMACHER_SUM:
      if (tfx_eq(a * b, TFX_K(1.0))) return TFX_K(1.0);
      return (a + b - TFX_K(2.0) * a * b) / (TFX_K(1.0) - a * b);
@endif
@if snorm_nilpotent_max
    case TFX_S_NILPOTENT_MAX:
      if (a + b < TFX_K(1.0) && !tfx_eq(a + b, TFX_K(1.0))) return tfx_max(a, b);
      return TFX_K(1.0);
@endif
@if snorm_normalized_sum
    case TFX_S_NORMALIZED_SUM: return (a + b) / tfx_max(TFX_K(1.0), a + b);
@endif
@if snorm_unbounded_sum
    case TFX_S_UNBOUNDED_SUM: return a + b;
@endif
    default: return TFX_NAN;
  }
}

/* Hedges are written outermost first; the innermost applies first. */
TFX_FN tfx_real tfx_hedges(const int* h, int n, tfx_real x) {
  while (n-- > 0) {
    switch (h[n]) {
@if hedge_not
      case TFX_H_NOT: x = TFX_K(1.0) - x; break;
@endif
@if hedge_very
      case TFX_H_VERY: x = x * x; break;
@endif
@if hedge_somewhat
      case TFX_H_SOMEWHAT: x = TFX_SQRT(x); break;
@endif
@if hedge_extremely
      case TFX_H_EXTREMELY:
        x = tfx_le(x, TFX_K(0.5))
                ? TFX_K(2.0) * x * x
                : TFX_K(1.0) - TFX_K(2.0) * (TFX_K(1.0) - x) * (TFX_K(1.0) - x);
        break;
@endif
@if hedge_seldom
      case TFX_H_SELDOM:
        x = tfx_le(x, TFX_K(0.5))
                ? TFX_SQRT(TFX_K(0.5) * x)
                : TFX_K(1.0) - TFX_SQRT(TFX_K(0.5) * (TFX_K(1.0) - x));
        break;
@endif
      default: break;
    }
  }
  return x;
}
)TFX"
                                        R"TFX(@if function
/* ---- Function terms: a postfix formula over the value slots ---- */
TFX_FN tfx_real tfx_round(tfx_real x) {
  return x > TFX_K(0.0) ? TFX_FLOOR(x + TFX_K(0.5)) : TFX_CEIL(x - TFX_K(0.5));
}
TFX_FN tfx_real tfx_fn1(int fn, tfx_real a) {
  switch (fn) {
    case 0: return -a;
    case 1: return tfx_eq(a, TFX_K(1.0)) ? TFX_K(0.0) : TFX_K(1.0);
    case 2: return TFX_ACOS(a);
    case 3: return TFX_ASIN(a);
    case 4: return TFX_ATAN(a);
    case 5: return TFX_CEIL(a);
    case 6: return TFX_COS(a);
    case 7: return TFX_COSH(a);
    case 8: return TFX_EXP(a);
    case 9: return tfx_abs(a);
    case 10: return TFX_FLOOR(a);
    case 11: return TFX_LOG(a);
    case 12: return TFX_LOG10(a);
    case 13: return tfx_round(a);
    case 14: return TFX_SIN(a);
    case 15: return TFX_SINH(a);
    case 16: return TFX_SQRT(a);
    case 17: return TFX_TAN(a);
    case 18: return TFX_TANH(a);
    case 19: return TFX_LOG1P(a);
    case 20: return TFX_ACOSH(a);
    case 21: return TFX_ASINH(a);
    case 22: return TFX_ATANH(a);
    default: return TFX_NAN;
  }
}
TFX_FN tfx_real tfx_fn2(int fn, tfx_real a, tfx_real b) {
  switch (fn) {
    case 0: return a + b;
    case 1: return a - b;
    case 2: return a * b;
    case 3: return a / b;
    case 4: return TFX_FMOD(a, b);
    case 5: return TFX_POW(a, b);
    case 6: return (tfx_eq(a, TFX_K(1.0)) && tfx_eq(b, TFX_K(1.0))) ? TFX_K(1.0) : TFX_K(0.0);
    case 7: return (tfx_eq(a, TFX_K(1.0)) || tfx_eq(b, TFX_K(1.0))) ? TFX_K(1.0) : TFX_K(0.0);
    case 8: return (tfx_real)tfx_gt(a, b);
    case 9: return (tfx_real)tfx_ge(a, b);
    case 10: return (tfx_real)tfx_eq(a, b);
    case 11: return (tfx_real)!tfx_eq(a, b);
    case 12: return (tfx_real)tfx_le(a, b);
    case 13: return (tfx_real)tfx_lt(a, b);
    case 14: return tfx_min(a, b);
    case 15: return tfx_max(a, b);
    case 16: return TFX_ATAN2(a, b);
    case 17: return TFX_FMOD(a, b);
    default: return TFX_NAN;
  }
}
TFX_FN tfx_real tfx_formula(const tfx_program* p, const int* f, tfx_real x, const tfx_real* slot) {
  tfx_real st[TFX_FORMULA_STACK];
  int n = 0;
  for (;; f += 2) {
    switch (f[0]) {
      case TFX_F_END: return n > 0 ? st[n - 1] : TFX_NAN;
      case TFX_F_NUM: st[n++] = p->params[f[1]]; break;
      case TFX_F_VAR: st[n++] = slot[f[1]]; break;
      case TFX_F_INPUT: {
        /* an input of the term's own system, as that system sees it (bounded when clamped) */
        const tfx_var* v = p->vars + f[1];
        st[n++] = v->clamp ? tfx_bound(slot[v->slot], v->min, v->max) : slot[v->slot];
        break;
      }
      case TFX_F_X: st[n++] = x; break;
      case TFX_F_FN1: st[n - 1] = tfx_fn1(f[1], st[n - 1]); break;
      case TFX_F_FN2: --n; st[n - 1] = tfx_fn2(f[1], st[n - 1], st[n]); break;
      default: return TFX_NAN;
    }
  }
}
@endif

/* ---- rules ---- */
typedef struct {
  tfx_real* slot;     /* n_slots values: external inputs, then every output */
  tfx_real* act_deg;  /* activation list: degree, term, implication */
  int* act_term;
  int* act_impl;
  int* act_n;         /* per output (index = slot - n_in): entries used */
  tfx_real* stack;
  tfx_real* line_a;   /* exact defuzzification: each entry's term at two points of a piece */
  tfx_real* line_b;
} tfx_work;

@if act
/* fuzzylite's activation degree of an output term: the aggregation of its activations so far. */
TFX_FN tfx_real tfx_activation(const tfx_program* p, const tfx_work* w, int var, int term) {
  const tfx_var* v = p->vars + var;
  int base = v->first_act, n = w->act_n[v->slot - p->n_in], k;
  tfx_real r = TFX_K(0.0);
  for (k = 0; k < n; ++k) {
    if (w->act_term[base + k] != term) continue;
    if (v->aggregation == TFX_S_NONE) r += w->act_deg[base + k];
    else r = tfx_snorm(v->aggregation, r, w->act_deg[base + k]);
  }
  return r;
}
@endif

TFX_FN tfx_real tfx_antecedent(const tfx_program* p, const tfx_system* sys, const tfx_block* b,
                               const int* c, tfx_work* w) {
  tfx_real* st = w->stack;
  int n = 0;
  for (;;) {
    switch (c[0]) {
      case TFX_OP_END: return n > 0 ? st[n - 1] : TFX_NAN;
      case TFX_OP_PROP: {
        /* var, term (-1: any), n_hedges, hedges… */
        tfx_real mu;
        if (c[2] == -2) { /* a disabled variable: 0, whatever the hedges */
          st[n++] = TFX_K(0.0);
          c += 4 + c[3];
          break;
        }
        if (c[2] < 0) {
          mu = TFX_K(1.0);
        } else {
          const tfx_var* v = p->vars + c[1];
          tfx_real x = w->slot[v->slot];
          if (v->clamp) x = tfx_bound(x, v->min, v->max);
          mu = tfx_membership(p, p->terms + c[2], x, sys, w->slot);
        }
        st[n++] = tfx_hedges(c + 4, c[3], mu);
        c += 4 + c[3];
        break;
      }
@if act
      case TFX_OP_ACT:
        st[n++] = tfx_hedges(c + 4, c[3], tfx_activation(p, w, c[1], c[2]));
        c += 4 + c[3];
        break;
@endif
      case TFX_OP_AND: --n; st[n - 1] = tfx_tnorm(b->conjunction, st[n - 1], st[n]); ++c; break;
      case TFX_OP_OR: --n; st[n - 1] = tfx_snorm(b->disjunction, st[n - 1], st[n]); ++c; break;
      case TFX_OP_NOT: st[n - 1] = TFX_K(1.0) - st[n - 1]; ++c; break;
      default: return TFX_NAN;
    }
  }
}
)TFX"
                                        R"TFX(
/* ---- aggregated output set ---- */
@if sampled
TFX_FN tfx_real tfx_aggregated(const tfx_program* p, const tfx_var* v, const tfx_work* w, int n,
                               tfx_real x, const tfx_system* sys) {
  tfx_real mu = TFX_K(0.0);
  int k;
  for (k = 0; k < n; ++k) {
    int e = v->first_act + k;
    tfx_real m = tfx_tnorm(w->act_impl[e], w->act_deg[e],
                           tfx_membership(p, p->terms + w->act_term[e], x, sys, w->slot));
    mu = tfx_snorm(v->aggregation, mu, m);
  }
  return mu;
}
@endif

@if sampled_centroid
TFX_FN tfx_real tfx_centroid(const tfx_program* p, const tfx_var* v, const tfx_work* w, int n,
                             const tfx_system* sys) {
  /* four interleaved partial sums, in the engine's order */
  tfx_real dx = (v->max - v->min) / (tfx_real)v->resolution;
  tfx_real a[4], b[4], x, y;
  int i, k;
  for (k = 0; k < 4; ++k) a[k] = b[k] = TFX_K(0.0);
  for (i = 0; i + 4 <= v->resolution; i += 4) {
    for (k = 0; k < 4; ++k) {
      x = v->min + ((tfx_real)(i + k) + TFX_K(0.5)) * dx;
      y = tfx_aggregated(p, v, w, n, x, sys);
      a[k] += y * x;
      b[k] += y;
    }
  }
  for (; i < v->resolution; ++i) {
    x = v->min + ((tfx_real)i + TFX_K(0.5)) * dx;
    y = tfx_aggregated(p, v, w, n, x, sys);
    a[0] += y * x;
    b[0] += y;
  }
  return ((a[0] + a[1]) + (a[2] + a[3])) / ((b[0] + b[1]) + (b[2] + b[3]));
}
@endif

@if sampled_bisector
TFX_FN tfx_real tfx_bisector(const tfx_program* p, const tfx_var* v, const tfx_work* w, int n,
                             const tfx_system* sys) {
  tfx_real dx = (v->max - v->min) / (tfx_real)v->resolution;
  tfx_real left_area = TFX_K(0.0), right_area = TFX_K(0.0), x_left = v->min, x_right = v->max;
  int counter = v->resolution, left = 0, right = 0;
  while (counter-- > 0) {
    if (tfx_le(left_area, right_area)) {
      x_left = v->min + ((tfx_real)left + TFX_K(0.5)) * dx;
      left_area += tfx_aggregated(p, v, w, n, x_left, sys);
      ++left;
    } else {
      /* the value is sampled on the midpoint grid, as the engine samples it */
      x_right = v->max - ((tfx_real)right + TFX_K(0.5)) * dx;
      right_area += tfx_aggregated(
          p, v, w, n, v->min + ((tfx_real)(v->resolution - 1 - right) + TFX_K(0.5)) * dx, sys);
      ++right;
    }
  }
  return (left_area * x_right + right_area * x_left) / (left_area + right_area);
}
@endif

@if sampled_maxima
/* Mean (of the first plateau), smallest or largest of maxima on the midpoint samples. */
TFX_FN tfx_real tfx_maxima(const tfx_program* p, const tfx_var* v, const tfx_work* w, int n,
                           const tfx_system* sys) {
  tfx_real dx = (v->max - v->min) / (tfx_real)v->resolution, ymax = -TFX_K(1.0);
  tfx_real xs = v->min, xl = v->max;
  int i, same_plateau = 0;
  for (i = 0; i < v->resolution; ++i) {
    tfx_real x = v->min + ((tfx_real)i + TFX_K(0.5)) * dx;
    tfx_real y = tfx_aggregated(p, v, w, n, x, sys);
    int eq = tfx_eq(y, ymax);
    if (v->defuzzifier == TFX_D_SOM) {
      if (!eq && y > ymax) { ymax = y; xs = x; }
    } else if (v->defuzzifier == TFX_D_LOM) {
      if (eq || y > ymax) { ymax = y; xl = x; }
    } else if (!eq && y > ymax) {
      ymax = y; xs = x; xl = x; same_plateau = 1;
    } else if (eq && same_plateau) {
      xl = x;
    } else if (!eq && y < ymax) {
      same_plateau = 0;
    }
  }
  if (v->defuzzifier == TFX_D_SOM) return xs;
  if (v->defuzzifier == TFX_D_LOM) return xl;
  return (xl + xs) / TFX_K(2.0);
}
@endif
)TFX"
                                        R"TFX(
@if exact
/* ---- exact (analytic) defuzzification of a piecewise-linear aggregated set ----
 * The sweep walks [min, max] between consecutive term vertices and implication kinks; on each such
 * piece every implied term is a line, their max is traced as an upper envelope, and each linear
 * segment of the envelope is integrated in closed form. No storage beyond a few scalars. */
TFX_FN int tfx_vertex_count(const tfx_term* t) {
  switch (t->type) {
@term_vertex_count_cases
    default: return 0;
  }
}
TFX_FN tfx_real tfx_vertex(const tfx_program* p, const tfx_term* t, int i) {
  const tfx_real* q = p->params + t->first_param;
  switch (t->type) {
@term_vertex_cases
    default: return q[i];
  }
}

typedef struct {
  int mode;                /* 0: area and moment; 1: bisector search; 2: height; 3: maxima */
  tfx_real origin;
  tfx_real area, moment;   /* mode 0, and the running area of mode 1 */
  tfx_real target, result; /* mode 1 */
  int found;
  tfx_real ymax, xs, xl, xp; /* modes 2 and 3: height, smallest, largest, end of first plateau */
  int plateau;               /* mode 3: 0 before the first maximum, 1 on it, 2 after it */
} tfx_exact_acc;

/* One linear segment (x0, y0) – (x1, y1) of the aggregated set, visited left to right. */
TFX_FN void tfx_exact_segment(tfx_exact_acc* acc, tfx_real x0, tfx_real y0, tfx_real x1,
                              tfx_real y1) {
  tfx_real hw = x1 - x0;
  if (!(hw > TFX_K(0.0))) return;
  if (y0 < TFX_K(0.0)) y0 = TFX_K(0.0);
  if (y1 < TFX_K(0.0)) y1 = TFX_K(0.0);
  if (acc->mode == 0) {
    /* moments about the range start, for accuracy */
    tfx_real xa = x0 - acc->origin, xb = x1 - acc->origin;
    acc->area += TFX_K(0.5) * hw * (y0 + y1);
    acc->moment += hw / TFX_K(6.0) * (xa * (TFX_K(2.0) * y0 + y1) + xb * (y0 + TFX_K(2.0) * y1));
  } else if (acc->mode == 1) {
    /* acc->target: the area still to cover */
    tfx_real a = TFX_K(0.5) * hw * (y0 + y1);
    if (acc->found) return;
    if (a < acc->target) {
      acc->target -= a;
    } else {
      /* solve y0 t + (y1 - y0) t^2 / (2 hw) = target for t in [0, hw] */
      tfx_real s = (y1 - y0) / hw, t;
      if (tfx_abs(s) < TFX_TINY) { /* a flat segment */
        t = acc->target / y0;
      } else {
        tfx_real disc = tfx_max(TFX_K(0.0), y0 * y0 + TFX_K(2.0) * s * acc->target);
        t = TFX_K(2.0) * acc->target / (y0 + TFX_SQRT(disc));
      }
      acc->result = x0 + tfx_min(tfx_max(t, TFX_K(0.0)), hw);
      acc->found = 1;
    }
  } else if (acc->mode == 2) {
    acc->ymax = tfx_max(acc->ymax, tfx_max(y0, y1));
  } else {
    /* fuzzylite's tolerance decides which values count as the maximum */
    int top0 = tfx_eq(y0, acc->ymax), top1 = tfx_eq(y1, acc->ymax);
    if (!top0 && !top1) {
      if (acc->plateau == 1) acc->plateau = 2;
      return;
    }
    if (acc->plateau == 0) {
      acc->xs = top0 ? x0 : x1;
      acc->xp = top1 ? x1 : acc->xs;
      acc->plateau = top1 ? 1 : 2;
    } else if (acc->plateau == 1) {
      if (top0 && top1) acc->xp = x1;
      else acc->plateau = 2;
    }
    acc->xl = top1 ? x1 : x0;
  }
}

/* The line through (xa, ma) and (xb, mb), at x. */
TFX_FN tfx_real tfx_line_at(tfx_real xa, tfx_real ma, tfx_real xb, tfx_real mb, tfx_real x) {
  return ma + (mb - ma) * (x - xa) / (xb - xa);
}

/* Implied membership of activation e on [z0, z1], where its term is the line through
 * (xa, ma), (xb, mb) and the implication has no kink: the values at both ends. */
TFX_FN void tfx_implied(int impl, tfx_real d, tfx_real xa, tfx_real ma, tfx_real xb, tfx_real mb,
                        tfx_real z0, tfx_real z1, tfx_real* i0, tfx_real* i1) {
  tfx_real a0 = tfx_line_at(xa, ma, xb, mb, z0), a1 = tfx_line_at(xa, ma, xb, mb, z1);
  tfx_real mm = TFX_K(0.5) * (a0 + a1);
  if (impl == TFX_N_PROD) {
    *i0 = d * a0;
    *i1 = d * a1;
  } else if (impl == TFX_N_BOUNDED_DIFFERENCE) {
    if (mm + d - TFX_K(1.0) > TFX_K(0.0)) {
      *i0 = a0 + d - TFX_K(1.0);
      *i1 = a1 + d - TFX_K(1.0);
    } else {
      *i0 = *i1 = TFX_K(0.0);
    }
  } else if (mm < d) {
    *i0 = a0;
    *i1 = a1;
  } else {
    *i0 = *i1 = d;
  }
}

TFX_FN void tfx_exact_sweep(const tfx_program* p, const tfx_var* v, const tfx_work* w, int n,
                            const tfx_system* sys, tfx_exact_acc* acc) {
  tfx_real x = v->min;
  int k, i;
  while (x < v->max) {
    /* next term vertex strictly after x: in between, every term is linear */
    tfx_real x1 = v->max, xa, xb, y;
    for (k = 0; k < n; ++k) {
      const tfx_term* t = p->terms + w->act_term[v->first_act + k];
      for (i = 0; i < tfx_vertex_count(t); ++i) {
        tfx_real c = tfx_vertex(p, t, i);
        if (c > x && c < x1) x1 = c;
      }
    }
    /* sample inside the piece: vertical sides sit on its ends */
    xa = x + (x1 - x) / TFX_K(3.0);
    xb = x + TFX_K(2.0) * (x1 - x) / TFX_K(3.0);
    for (k = 0; k < n; ++k) {
      const tfx_term* t = p->terms + w->act_term[v->first_act + k];
      w->line_a[k] = tfx_membership(p, t, xa, sys, w->slot);
      w->line_b[k] = tfx_membership(p, t, xb, sys, w->slot);
    }
    y = x;
    while (y < x1) {
      /* next implication kink (a term line crossing its clipping level) after y */
      tfx_real y1 = x1, z = y;
      for (k = 0; k < n; ++k) {
        int e = v->first_act + k;
        tfx_real ma = w->line_a[k], mb = w->line_b[k];
        tfx_real level = w->act_impl[e] == TFX_N_BOUNDED_DIFFERENCE
                             ? TFX_K(1.0) - w->act_deg[e] : w->act_deg[e];
        if (w->act_impl[e] != TFX_N_PROD && mb != ma) {
          tfx_real c = xa + (level - ma) * (xb - xa) / (mb - ma);
          if (c > y && c < y1) y1 = c;
        }
      }
      /* on (y, y1) every implied term is a line */
      while (z < y1) {
        tfx_real z1 = y1, f0 = TFX_K(0.0), f1 = TFX_K(0.0), slope = TFX_K(0.0);
        int best = -1;
        if (v->aggregation == TFX_S_MAX) {
          /* the upper envelope leaves z on the highest line (the steepest among ties) … */
          for (k = 0; k < n; ++k) {
            int e = v->first_act + k;
            tfx_real i0, i1, s;
            tfx_implied(w->act_impl[e], w->act_deg[e], xa, w->line_a[k], xb, w->line_b[k], z, y1,
                        &i0, &i1);
            s = (i1 - i0) / (y1 - z);
            /* values within rounding of each other tie: the steeper line leads after z */
            if (best < 0 || i0 > f0 + TFX_TIE * (TFX_K(1.0) + tfx_abs(f0)) ||
                (i0 >= f0 - TFX_TIE * (TFX_K(1.0) + tfx_abs(f0)) && s > slope)) {
              best = k;
              f0 = i0;
              slope = s;
            }
          }
          /* … and follows it until a steeper line overtakes it */
          for (k = 0; k < n; ++k) {
            int e = v->first_act + k;
            tfx_real i0, i1, s;
            if (k == best) continue;
            tfx_implied(w->act_impl[e], w->act_deg[e], xa, w->line_a[k], xb, w->line_b[k], z, y1,
                        &i0, &i1);
            s = (i1 - i0) / (y1 - z);
            if (s > slope) {
              tfx_real c = z + (f0 - i0) / (s - slope);
              if (c > z && c < z1) z1 = c;
            }
          }
          f1 = f0 + slope * (z1 - z);
          tfx_exact_segment(acc, z, f0, z1, f1);
          z = z1;
        } else {
          for (k = 0; k < n; ++k) {
            int e = v->first_act + k;
            tfx_real i0, i1;
            tfx_implied(w->act_impl[e], w->act_deg[e], xa, w->line_a[k], xb, w->line_b[k], z, y1,
                        &i0, &i1);
            f0 += i0;
            f1 += i1;
          }
          if (v->aggregation == TFX_S_BOUNDED_SUM &&
              (f0 - TFX_K(1.0)) * (f1 - TFX_K(1.0)) < TFX_K(0.0)) {
            tfx_real c = z + (TFX_K(1.0) - f0) * (y1 - z) / (f1 - f0);
            tfx_exact_segment(acc, z, tfx_min(f0, TFX_K(1.0)), c, TFX_K(1.0));
            tfx_exact_segment(acc, c, TFX_K(1.0), y1, tfx_min(f1, TFX_K(1.0)));
          } else if (v->aggregation == TFX_S_BOUNDED_SUM) {
            tfx_exact_segment(acc, z, tfx_min(f0, TFX_K(1.0)), y1, tfx_min(f1, TFX_K(1.0)));
          } else {
            tfx_exact_segment(acc, z, f0, y1, f1);
          }
          z = y1;
        }
      }
      y = y1;
    }
    x = x1;
  }
}

TFX_FN tfx_real tfx_exact(const tfx_program* p, const tfx_var* v, const tfx_work* w, int n,
                          const tfx_system* sys) {
  tfx_exact_acc acc;
  acc.mode = 0;
  acc.area = acc.moment = acc.target = acc.result = TFX_K(0.0);
  acc.found = 0;
  acc.ymax = TFX_K(0.0);
  acc.xs = v->min;
  acc.xl = acc.xp = v->max;
  acc.plateau = 0;
  acc.origin = v->min;
  if (v->defuzzifier == TFX_D_CENTROID || v->defuzzifier == TFX_D_BISECTOR) {
    tfx_exact_sweep(p, v, w, n, sys, &acc);
    if (v->defuzzifier == TFX_D_CENTROID) return acc.origin + acc.moment / acc.area;
    if (!(acc.area > TFX_K(0.0))) return TFX_NAN;
    acc.mode = 1;
    acc.target = TFX_K(0.5) * acc.area;
    tfx_exact_sweep(p, v, w, n, sys, &acc);
    return acc.found ? acc.result : v->max;
  }
  acc.mode = 2;
  acc.ymax = -TFX_K(1.0);
  tfx_exact_sweep(p, v, w, n, sys, &acc);
  acc.mode = 3;
  tfx_exact_sweep(p, v, w, n, sys, &acc);
  if (v->defuzzifier == TFX_D_SOM) return acc.xs;
  if (v->defuzzifier == TFX_D_LOM) return acc.xl;
  return (acc.xs + acc.xp) / TFX_K(2.0);
}
@endif
)TFX"
                                        R"TFX(
@if tsukamoto
/* ---- Tsukamoto: the x at which a monotonic term reaches the activation degree ---- */
TFX_FN tfx_real tfx_tsukamoto(const tfx_program* p, const tfx_term* t, tfx_real w, tfx_real min,
                              tfx_real max, const tfx_system* sys, const tfx_real* slot) {
  const tfx_real* q = p->params + t->first_param;
  tfx_real a, b, d;
  (void)min;
  (void)max;
  switch (t->type) {
@term_tsukamoto_cases
    default: return tfx_membership(p, t, w, sys, slot);
  }
}
@endif

@if weighted
TFX_FN tfx_real tfx_weighted(const tfx_program* p, const tfx_var* v, const tfx_work* w, int n,
                             const tfx_system* sys) {
  tfx_real sum = TFX_K(0.0), weights = TFX_K(0.0);
  int k;
  for (k = 0; k < n; ++k) {
    int e = v->first_act + k;
    const tfx_term* t = p->terms + w->act_term[e];
    tfx_real d = w->act_deg[e], z;
@if tsukamoto
    if (!t->tsk) z = tfx_tsukamoto(p, t, d, v->min, v->max, sys, w->slot);
    else
@endif
      z = tfx_membership(p, t, d, sys, w->slot);
    sum += d * z;
    weights += d;
  }
  if (v->defuzzifier == TFX_D_WEIGHTED_SUM) return sum;
  return sum / weights;
}
@endif

/* ---- one evaluation of every system in order ---- */
TFX_FN void tfx_run(const tfx_program* p, const tfx_real* in, tfx_real* out, tfx_real* previous,
                    tfx_work* w) {
  int s, i, j, r, c;
  for (i = 0; i < p->n_in; ++i) w->slot[i] = in[i];
  for (i = p->n_in; i < p->n_slots; ++i) w->slot[i] = TFX_NAN;
  for (s = 0; s < p->n_systems; ++s) {
    const tfx_system* sys = p->systems + s;
    for (i = 0; i < sys->n_outputs; ++i) w->act_n[p->vars[sys->first_output + i].slot - p->n_in] = 0;
    for (i = 0; i < sys->n_blocks; ++i) {
      const tfx_block* b = p->blocks + sys->first_block + i;
      for (r = 0; r < b->n_rules; ++r) {
        const tfx_rule* rule = p->rules + b->first_rule + r;
        tfx_real degree = rule->weight * tfx_antecedent(p, sys, b, p->code + rule->antecedent, w);
        const int* cq = p->code + rule->first_consequent;
        /* fuzzylite fires a rule whose degree is above zero by more than its 1e-6 tolerance */
        if (!(degree > TFX_K(0.0)) || tfx_eq(degree, TFX_K(0.0))) continue;
        for (c = 0; c < rule->n_consequents; ++c) {
          const tfx_var* v = p->vars + cq[0];
          int o = v->slot - p->n_in;
          int e = v->first_act + w->act_n[o];
          w->act_deg[e] = tfx_hedges(cq + 3, cq[2], degree);
          w->act_term[e] = cq[1];
          w->act_impl[e] = b->implication;
          ++w->act_n[o];
          cq += 3 + cq[2];
        }
      }
    }
    for (i = 0; i < sys->n_outputs; ++i) {
      const tfx_var* v = p->vars + sys->first_output + i;
      int o = v->slot - p->n_in, n = w->act_n[o], nan_input = 0;
      tfx_real value = TFX_NAN;
      for (j = 0; j < v->n_nan_deps; ++j) {
        if (TFX_ISNAN(w->slot[p->code[v->first_nan_dep + j]])) nan_input = 1;
      }
      if (v->defuzzifier < 0 || nan_input) {
        /* a disabled output, or the NaN rule: an input its rules read is NaN */
        w->slot[v->slot] = TFX_NAN;
        continue;
      }
@if mamdani
      if (v->aggregation == TFX_S_MAX && v->defuzzifier <= TFX_D_LOM) {
        /* max of monotone implications: one entry per term and implication with the largest
           degree gives the same set, exactly, with fewer terms to evaluate */
        int a, b, kept = 0, base = v->first_act;
        for (a = 0; a < n; ++a) {
          for (b = 0; b < kept; ++b) {
            if (w->act_term[base + b] == w->act_term[base + a] &&
                w->act_impl[base + b] == w->act_impl[base + a]) {
              w->act_deg[base + b] = tfx_max(w->act_deg[base + b], w->act_deg[base + a]);
              break;
            }
          }
          if (b == kept) {
            w->act_term[base + kept] = w->act_term[base + a];
            w->act_impl[base + kept] = w->act_impl[base + a];
            w->act_deg[base + kept] = w->act_deg[base + a];
            ++kept;
          }
        }
        n = kept;
      }
@endif
      if (n > 0) {
        switch (v->defuzzifier) {
@if weighted
          case TFX_D_WEIGHTED_AVERAGE:
          case TFX_D_WEIGHTED_SUM: value = tfx_weighted(p, v, w, n, sys); break;
@endif
@if mamdani
          default:
@endif
@if exact
            if (v->resolution == 0) { value = tfx_exact(p, v, w, n, sys); break; }
@endif
@if sampled_centroid
            if (v->defuzzifier == TFX_D_CENTROID) { value = tfx_centroid(p, v, w, n, sys); break; }
@endif
@if sampled_bisector
            if (v->defuzzifier == TFX_D_BISECTOR) { value = tfx_bisector(p, v, w, n, sys); break; }
@endif
@if sampled_maxima
            value = tfx_maxima(p, v, w, n, sys);
@endif
@if mamdani
            break;
@endif
        }
      }
      if (TFX_ISNAN(value)) {
        /* no rule fired, or the fired set has no area to defuzzify: the default */
        value = (v->lock_previous && previous && !TFX_ISNAN(previous[o])) ? previous[o]
                                                                         : v->default_value;
      }
      if (v->clamp) value = tfx_bound(value, v->min, v->max);
      if (previous && v->lock_previous && value - value == TFX_K(0.0)) previous[o] = value;
      w->slot[v->slot] = value;
    }
  }
  for (i = 0; i < p->n_out; ++i) out[i] = w->slot[p->n_in + i];
}
)TFX";

}  // namespace terrafis::fis::detail
