#include "analysis/review/bottom_line.hpp"

#include <cmath>

#include <fmt/format.h>

#include "model/enum_names.hpp"
#include "model/number_text.hpp"

namespace sjacert {

namespace {

/// The rows that make up the certificate, in the order the binding condition is looked for:
/// the conditions at θ̂ (they name the change most plainly), then over the box.
constexpr ReviewCondition kCertificateRows[] = {
    ReviewCondition::Decomposition, ReviewCondition::Dominance,    ReviewCondition::BetaBound,
    ReviewCondition::KsCondition,   ReviewCondition::Assumption3,  ReviewCondition::BoxDominance,
    ReviewCondition::BoxBeta,       ReviewCondition::BoxKs};

const ConditionVerdict* row(const ReviewResult& r, ReviewCondition c) {
  for (const ConditionVerdict& v : r.verdicts)
    if (v.condition == c) return &v;
  return nullptr;
}

/// The configured index of analysis state i.
int configured_state(const CertificationResult& p, Eigen::Index i) {
  return i < static_cast<Eigen::Index>(p.state_order.size()) ? p.state_order[static_cast<std::size_t>(i)]
                                                              : static_cast<int>(i);
}

std::string scaling_change(const ScalingWindow& w, const char* test) {
  switch (w.status) {
    case ScalingStatus::None: return fmt::format("no scaling c of k_s satisfies {}", test);
    case ScalingStatus::Unbounded:
      return w.c_lower > 1.0 ? fmt::format("scale k_s by at least {} for {} (it holds for every c > {})", format_number(w.c_lower), test,
                                           format_number(w.c_lower))
                             : fmt::format("{} holds for every scaling c > {} of k_s", test, format_number(w.c_lower));
    case ScalingStatus::Window:
      if (w.c_lower > 1.0)
        return fmt::format("scale k_s by c in ({}, {}) for {} (it holds exactly there)", format_number(w.c_lower), format_number(w.c_upper), test);
      if (w.c_upper < 1.0)
        return fmt::format("scale k_s down by c in ({}, {}) for {} (it holds exactly there)", format_number(w.c_lower),
                           format_number(w.c_upper), test);
      return fmt::format("{} holds for k_s scaled by c in ({}, {})", test, format_number(w.c_lower), format_number(w.c_upper));
  }
  return "";
}

void changes_for(const ReviewResult& r, ReviewCondition c, std::vector<std::string>& out) {
  const CertificationResult* p = r.point ? &*r.point : nullptr;
  const double box = r.box ? r.box->analysis.box.p : NAN;
  switch (c) {
    case ReviewCondition::Decomposition:
      out.push_back("X = Omega K has a leading minor <= 0 at theta_hat: no gain changes that; change the allocation "
                    "K or the state order (sjacert design)");
      break;
    case ReviewCondition::Dominance:
      out.push_back("T is not diagonally dominant (21) at theta_hat: no gain changes that; change the allocation K "
                    "or the state order (sjacert design)");
      break;
    case ReviewCondition::BetaBound:
      if (p && p->conditions_evaluated && std::isfinite(p->beta.required))
        for (Eigen::Index i = 0; i < p->beta.given.size(); ++i)
          if (!(p->beta.given(i) > p->beta.required)) {
            const int k = configured_state(*p, i);
            out.push_back(fmt::format("beta_{0}{0} (gains.beta[{1}]) must exceed {2} (it is {3})", k + 1, k,
                                      format_number(p->beta.required), format_number(p->beta.given(i))));
          }
      break;
    case ReviewCondition::KsCondition:
      if (p && p->conditions_evaluated) {
        out.push_back(scaling_change(p->ks.scaling, "(46)"));
        if (!p->ks.W_passed) out.push_back(scaling_change(p->ks.W_scaling, "W > 0"));
      }
      break;
    case ReviewCondition::Assumption3:
    case ReviewCondition::BoxDominance:
      if (r.box && r.box->p_star.status != PStarStatus::FailsAtNominal) {
        std::string s = fmt::format("p* = {} < box {}: shrink the box to a deviation of at most {}", format_number(r.box->p_star.p_star),
                                    format_number(box), format_number(r.box->p_star.p_star));
        if (r.design && r.design->best_p_star > r.box->p_star.p_star)
          s += fmt::format(", or use the designed {} (p* = {}, sjacert design --out)",
                           r.design->best_kind == DesignKind::Allocation ? "allocation" : "state order",
                           format_number(r.design->best_p_star));
        out.push_back(s);
      }
      break;
    case ReviewCondition::BoxBeta:
      if (r.box)
        for (const BoxWorstCase& w : r.box->analysis.beta)
          if (w.method == BoxMethod::Verified && std::isfinite(w.worst))
            out.push_back(fmt::format("every beta_ii must exceed {} (the proven bound of beta_required over the box; "
                                      "min beta_ii is {})",
                                      format_number(w.worst), format_number(r.box->analysis.beta_given)));
      break;
    case ReviewCondition::BoxKs:
      if (r.box && r.box->p_star_certificate.status == PStarStatus::Bracketed)
        out.push_back(fmt::format("p*_cert = {} < box {}: every condition holds up to that deviation only",
                                  format_number(r.box->p_star_certificate.p_star), format_number(box)));
      break;
    default: break;
  }
}

}  // namespace

BottomLine bottom_line(const ReviewResult& r) {
  BottomLine b;
  for (const ConditionVerdict& v : r.verdicts) {
    VerdictCounts& k = b.counts;
    if (v.status == VerdictStatus::NotCovered) {
      ++k.not_covered;
      continue;
    }
    const bool holds = v.status == VerdictStatus::Holds;
    switch (v.guarantee) {
      case GuaranteeKind::Exact:
      case GuaranteeKind::Verified: (holds ? k.proofs_hold : k.proofs_fail)++; break;
      case GuaranteeKind::Sampled: (holds ? k.sampled_hold : k.sampled_fail)++; break;
      case GuaranteeKind::Optimized: (holds ? k.optimized_hold : k.optimized_fail)++; break;
      case GuaranteeKind::None: ++k.not_covered; break;
    }
  }
  const bool paper_sign = r.configuration.scenario.controller.mu1_sign != Mu1Sign::Convergent;
  const ConditionVerdict* failing = nullptr;
  const ConditionVerdict* open = nullptr;
  for (ReviewCondition c : kCertificateRows) {
    const ConditionVerdict* v = row(r, c);
    if (!v || v->status == VerdictStatus::NotCovered) {
      if (!open && v) open = v;
      continue;
    }
    if (v->status == VerdictStatus::Fails && !failing) failing = v;
  }
  if (paper_sign) {
    b.certified = false;
    b.decided = true;
    b.binding = ReviewCondition::KsCondition;
    b.line = "NOT CERTIFIED: controller.mu1_sign = \"paper\": the proof of Theorem 1 needs the convergent sign of (16)";
    b.changes.push_back("set controller.mu1_sign = \"convergent\"");
    return b;
  }
  if (failing) {
    b.decided = true;
    b.binding = failing->condition;
    b.line = fmt::format("NOT CERTIFIED: {} fails ({}; {})", failing->title, failing->value_text, failing->guarantee_text);
    changes_for(r, failing->condition, b.changes);
    return b;
  }
  if (open) {
    b.binding = open->condition;
    b.line = fmt::format("NOT CERTIFIED: {} is not covered ({})", open->title, open->message);
    return b;
  }
  b.certified = true;
  b.decided = true;
  b.binding = ReviewCondition::BoxKs;
  b.line = "CERTIFIED: every condition of Theorem 1 is proven for every parameter point of the configured box";
  return b;
}

}  // namespace sjacert
