#pragma once
/// From estimates to the uncertainty box that certify, envelope and design take.
///
/// Per array j the box is centred on the estimates θ̂_j and bounded by the confidence interval
/// [lo, hi] of each parameter, relative to the estimate:
///     θ*_j / θ̂_j ∈ [1 − minus_j, 1 + plus_j],   minus_j = 1 − lo/θ̂_j,  plus_j = hi/θ̂_j − 1.
/// From bench data the box covers every true θ* with the intervals' joint confidence, which is
/// at least 1 − 2m·(1 − L) by Bonferroni (each interval alone has level L), under the
/// assumptions of the identification; from a flight log each interval bounds the estimate's
/// error under the model-error condition of analysis/identification/flight_identification.hpp, so the box
/// covers θ* when that condition holds (deterministically, for all arrays at once).  Parameters held at the scenario's value keep the scenario's estimate
/// and its (symmetric) deviation.  A box is formed only when the identification's status is
/// Identified (not when its residuals reject the model or the solver failed), every parameter
/// is estimated or held, and every lower end is positive (minus < 1).

#include <array>
#include <string>
#include <string_view>
#include <utility>

#include <Eigen/Dense>

#include "analysis/identification/identification.hpp"
#include "model/scenario.hpp"

namespace sjacert {

enum class BoxStatus { Formed, NotIdentifiable, NotPositive, Rejected };
inline constexpr std::array<std::pair<BoxStatus, std::string_view>, 4> kBoxStatusNames{
    {{BoxStatus::Formed, "formed"}, {BoxStatus::NotIdentifiable, "not_identifiable"},
     {BoxStatus::NotPositive, "not_positive"}, {BoxStatus::Rejected, "rejected"}}};
constexpr const auto& enum_names(BoxStatus) { return kBoxStatusNames; }

/// The box in the scenario's own terms: put theta_hat into Scenario::theta_hat and uncertainty
/// into Scenario::uncertainty (its source says where the box came from: data file, method and
/// level).
struct IdentifiedBox {
  BoxStatus status = BoxStatus::NotIdentifiable;
  std::string message;
  SjaParameters theta_hat;  ///< the estimates (or held values)
  Uncertainty uncertainty;  ///< relative bounds per array, and the source line
};

/// The box of `result`; `scenario` supplies the held parameters.  `command` names how the
/// result was made, for the source line (e.g. "identify --bench bench.csv").
IdentifiedBox identified_box(const IdentificationResult& result, const Scenario& scenario,
                             const std::string& command);

}  // namespace sjacert
