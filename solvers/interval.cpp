#include "solvers/interval.hpp"

namespace sjacert {

Interval sqr(Interval a) {
  const double l = a.mig(), h = a.mag();
  return {l == 0.0 ? 0.0 : next_down(l * l), next_up(h * h)};
}

Interval sqrt(Interval a) {
  const double l = std::max(a.lo, 0.0), h = std::max(a.hi, 0.0);
  return {l == 0.0 ? 0.0 : next_down(std::sqrt(l)), next_up(std::sqrt(h))};
}

}  // namespace sjacert
