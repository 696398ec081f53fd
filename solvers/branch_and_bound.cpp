#include "solvers/branch_and_bound.hpp"

#include <algorithm>
#include <cmath>
#include <queue>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>

#include "solvers/option_check.hpp"
#include "solvers/parallel_for.hpp"

namespace sjacert {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Entry {
  double lower;
  long id;  // insertion order: ties are broken deterministically
  std::size_t slot;
  bool operator>(const Entry& o) const { return lower > o.lower || (lower == o.lower && id > o.id); }
};

}  // namespace

void BranchAndBoundOptions::validate() const {
  using option_check::require;
  constexpr std::string_view o = "BranchAndBoundOptions";
  require(!std::isnan(threshold), o, "threshold", threshold, "must not be NaN (-inf: minimisation mode)");
  require(abs_tolerance >= 0.0 && std::isfinite(abs_tolerance), o, "abs_tolerance", abs_tolerance,
          "must be finite and >= 0");
  require(rel_tolerance >= 0.0 && std::isfinite(rel_tolerance), o, "rel_tolerance", rel_tolerance,
          "must be finite and >= 0");
  require(max_boxes >= 1, o, "max_boxes", static_cast<double>(max_boxes), "must be at least 1");
  require(min_relative_width > 0.0 && min_relative_width < 1.0, o, "min_relative_width", min_relative_width,
          "must lie in (0, 1)");
  require(round_size >= 1, o, "round_size", round_size, "must be at least 1");
  require(threads >= 0, o, "threads", threads, "must be at least 0 (0: every hardware thread)");
  require(progress_interval >= 1, o, "progress_interval", static_cast<double>(progress_interval),
          "must be at least 1");
}

BranchAndBoundResult branch_and_bound_minimize(const BoxBounder& bound, const Eigen::VectorXd& lo0,
                                               const Eigen::VectorXd& hi0,
                                               const BranchAndBoundOptions& options) {
  return branch_and_bound_minimize(std::vector<BoxBounder>{bound}, lo0, hi0, options);
}

BranchAndBoundResult branch_and_bound_minimize(const std::vector<BoxBounder>& workers, const Eigen::VectorXd& lo0,
                                               const Eigen::VectorXd& hi0,
                                               const BranchAndBoundOptions& options) {
  options.validate();
  const int d = static_cast<int>(lo0.size());
  if (d < 1 || d > kMaxBranchDimension || hi0.size() != d)
    throw std::invalid_argument(fmt::format("branch_and_bound_minimize: dimension must be in [1, {}] and lo, hi agree", kMaxBranchDimension));
  if (workers.empty()) throw std::invalid_argument("branch_and_bound_minimize: no bounder");
  for (int j = 0; j < d; ++j)
    if (!(std::isfinite(lo0(j)) && std::isfinite(hi0(j)) && lo0(j) <= hi0(j)))
      throw std::invalid_argument(fmt::format("branch_and_bound_minimize: bad box side {}: [{}, {}]", j, lo0(j), hi0(j)));
  const bool decision = std::isfinite(options.threshold);
  const auto ud = static_cast<std::size_t>(d);

  // Arena of boxes: slot s holds lo at [5 d s, 5 d s + d), hi after it, then the influences its
  // bound reported, then the full extent (OpenBoxes) lo and hi; freed slots reused.
  std::vector<double> arena;
  std::vector<std::size_t> free_slots;
  auto alloc = [&]() -> std::size_t {
    if (!free_slots.empty()) {
      const std::size_t s = free_slots.back();
      free_slots.pop_back();
      return s;
    }
    arena.resize(arena.size() + 5 * ud);
    return arena.size() / (5 * ud) - 1;
  };
  auto lo_of = [&](std::size_t s) { return &arena[5 * ud * s]; };
  auto hi_of = [&](std::size_t s) { return &arena[5 * ud * s + ud]; };
  auto influence_of = [&](std::size_t s) { return &arena[5 * ud * s + 2 * ud]; };
  auto full_lo_of = [&](std::size_t s) { return &arena[5 * ud * s + 3 * ud]; };
  auto full_hi_of = [&](std::size_t s) { return &arena[5 * ud * s + 4 * ud]; };
  // A new box lo ≤ x ≤ hi, its own full extent.
  auto new_box = [&](const double* lo, const double* hi) {
    const std::size_t s = alloc();
    std::copy(lo, lo + d, lo_of(s));
    std::copy(hi, hi + d, hi_of(s));
    std::copy(lo, lo + d, full_lo_of(s));
    std::copy(hi, hi + d, full_hi_of(s));
    return s;
  };

  std::array<double, kMaxBranchDimension> root_width{};
  for (int j = 0; j < d; ++j) root_width[static_cast<std::size_t>(j)] = hi0(j) - lo0(j);

  BranchAndBoundResult result;
  result.point = 0.5 * (lo0 + hi0);
  double discarded_lower = kInf;  // min lower bound of boxes dropped as proved or pruned
  double unsplittable_lower = kInf;
  bool unsplittable = false;

  // What bounding one box gave: its lower bound, whether the bounder settled it otherwise, the
  // best upper bound met on the way and its point, and the boxes bounded (with the faces).
  struct Evaluation {
    double lower = -kInf, upper = kInf;
    bool proved = false;
    long boxes = 0;
    std::array<double, kMaxBranchDimension> point{};
  };
  // Bound box s with worker w's bounder (with face reduction by monotonicity).  Reads only the
  // box's slot and `relevant_below`, writes only the slot and `ev`: boxes of a round may be
  // bounded side by side.
  auto evaluate = [&](std::size_t s, int w, double relevant_below, Evaluation& ev) {
    double* lo = lo_of(s);
    double* hi = hi_of(s);
    BoxBound bb;
    for (int pass = 0; pass <= d; ++pass) {
      bb.relevant_below = relevant_below;
      bb.lower = -kInf;
      bb.upper = kInf;
      for (int j = 0; j < d; ++j) {
        const auto uj = static_cast<std::size_t>(j);
        bb.point[uj] = lo[j] == hi[j] ? lo[j] : std::clamp(0.5 * lo[j] + 0.5 * hi[j], lo[j], hi[j]);
        bb.monotone[uj] = 0;
        bb.influence[uj] = 0.0;
      }
      bb.proved = false;
      workers[static_cast<std::size_t>(w)](lo, hi, bb);
      ++ev.boxes;
      if (bb.upper < ev.upper) {
        ev.upper = bb.upper;
        ev.point = bb.point;
      }
      if (!options.use_monotonicity || (decision && bb.proved)) break;
      bool reduced = false;
      for (int j = 0; j < d; ++j) {
        const auto uj = static_cast<std::size_t>(j);
        if (lo[j] == hi[j]) continue;
        if (bb.monotone[uj] > 0) { hi[j] = lo[j]; reduced = true; }
        else if (bb.monotone[uj] < 0) { lo[j] = hi[j]; reduced = true; }
      }
      if (!reduced) break;
    }
    std::copy(bb.influence.begin(), bb.influence.begin() + d, influence_of(s));
    ev.lower = bb.lower;
    ev.proved = bb.proved;
  };
  // Take an evaluation into the result (in the order of the round, so the result does not
  // depend on which worker bounded what).
  auto account = [&](const Evaluation& ev) {
    result.boxes += ev.boxes;
    if (ev.upper < result.upper) {
      result.upper = ev.upper;
      result.point = Eigen::Map<const Eigen::VectorXd>(ev.point.data(), d);
    }
  };

  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
  long next_id = 0;
  auto finish = [&](BranchAndBoundStatus status, double live_lower) {
    result.status = status;
    result.lower = std::min({live_lower, discarded_lower, unsplittable_lower});
    if (status == BranchAndBoundStatus::Counterexample) result.lower = std::min(result.lower, result.upper);
    result.lower = std::min(result.lower, result.upper);
    return result;
  };
  auto tolerance = [&] { return options.abs_tolerance + options.rel_tolerance * std::fabs(result.upper); };
  // The live boxes' full extents, when the budget runs out (OpenBoxes).
  auto keep_open = [&] {
    if (!(decision && options.keep_open) || unsplittable) return;
    auto open = std::make_shared<OpenBoxes>();
    open->root_lo = lo0;
    open->root_hi = hi0;
    open->threshold = options.threshold;
    open->proven_lower = discarded_lower;
    open->boxes.reserve(2 * ud * queue.size());
    while (!queue.empty()) {
      const std::size_t s = queue.top().slot;
      queue.pop();
      open->boxes.insert(open->boxes.end(), full_lo_of(s), full_lo_of(s) + d);
      open->boxes.insert(open->boxes.end(), full_hi_of(s), full_hi_of(s) + d);
    }
    result.open = std::move(open);
  };

  // Offer a freshly bounded box to the queue (or drop it).
  auto offer = [&](std::size_t s, const Evaluation& ev) -> bool {  // true: stop (counterexample)
    if (decision && result.upper <= options.threshold) return true;
    if (decision ? (ev.lower > options.threshold || ev.proved) : ev.lower >= result.upper - tolerance()) {
      discarded_lower = std::min(discarded_lower, ev.lower);
      free_slots.push_back(s);
      return false;
    }
    queue.push({ev.lower, next_id++, s});
    result.max_queue = std::max<long>(result.max_queue, static_cast<long>(queue.size()));
    return false;
  };

  const int threads = std::max(1, std::min<int>(static_cast<int>(workers.size()), resolve_threads(options.threads)));
  const int round_size = std::max(1, options.round_size);
  std::vector<std::size_t> children;
  std::vector<Evaluation> evaluations;
  children.reserve(2 * static_cast<std::size_t>(round_size));
  // Bound the boxes `children` side by side and account for them in order.
  auto evaluate_children = [&] {
    evaluations.assign(children.size(), Evaluation{});
    const double relevant_below = decision ? options.threshold : result.upper;
    const auto count = static_cast<std::int64_t>(children.size());
    if (threads > 1 && count > 1)
      parallel_for(
          count,
          [&](std::int64_t i, int w) {
            evaluate(children[static_cast<std::size_t>(i)], w, relevant_below, evaluations[static_cast<std::size_t>(i)]);
          },
          {threads, {}});
    else
      for (std::size_t i = 0; i < children.size(); ++i) evaluate(children[i], 0, relevant_below, evaluations[i]);
    for (std::size_t i = 0; i < children.size(); ++i) account(evaluations[i]);
  };
  // Offer the bounded `children` in order; true: a counterexample ended the decision.
  auto offer_children = [&] {
    for (std::size_t i = 0; i < children.size(); ++i)
      if (offer(children[i], evaluations[i])) {
        for (std::size_t k = i + 1; k < children.size(); ++k) free_slots.push_back(children[k]);
        result.message = fmt::format("counterexample found after {} boxes", result.boxes);
        double lower = evaluations[i].lower;
        for (std::size_t k = i + 1; k < children.size(); ++k) lower = std::min(lower, evaluations[k].lower);
        finish(BranchAndBoundStatus::Counterexample, std::min(lower, queue.empty() ? kInf : queue.top().lower));
        return true;
      }
    return false;
  };

  const OpenBoxes* warm = options.warm_start;
  if (warm && warm->root_lo.size() != d)
    throw std::invalid_argument("branch_and_bound_minimize: the warm start's dimension differs from the box's");
  result.warm_started = warm && decision && warm->threshold >= options.threshold && warm->root_hi.size() == d &&
                        (warm->root_lo.array() <= lo0.array()).all() && (hi0.array() <= warm->root_hi.array()).all();
  if (result.warm_started) {
    // The earlier decision's open boxes that meet this root, clipped to it, in chunks.
    discarded_lower = warm->proven_lower;
    const long total = warm->count();
    constexpr long kChunk = 4096;
    std::array<double, kMaxBranchDimension> lo{}, hi{};
    for (long first = 0; first < total; first += kChunk) {
      children.clear();
      for (long b = first; b < std::min(total, first + kChunk); ++b) {
        const double* wlo = &warm->boxes[2 * ud * static_cast<std::size_t>(b)];
        const double* whi = wlo + d;
        bool meets = true;
        for (int j = 0; j < d && meets; ++j) {
          const auto uj = static_cast<std::size_t>(j);
          lo[uj] = std::max(wlo[j], lo0(j));
          hi[uj] = std::min(whi[j], hi0(j));
          meets = lo[uj] <= hi[uj];
        }
        if (meets) children.push_back(new_box(lo.data(), hi.data()));
      }
      result.seeds += static_cast<long>(children.size());
      evaluate_children();
      if (offer_children()) return result;
    }
  } else {
    const std::size_t s = new_box(lo0.data(), hi0.data());
    Evaluation ev;
    evaluate(s, 0, decision ? options.threshold : result.upper, ev);
    account(ev);
    if (offer(s, ev)) {
      result.message = "counterexample at the first point";
      return finish(BranchAndBoundStatus::Counterexample, ev.lower);
    }
  }
  long last_progress = 0;
  while (!queue.empty()) {
    const Entry top = queue.top();
    const double live_lower = std::min(top.lower, unsplittable_lower);
    if (!decision && result.upper == -kInf) {  // f = −∞ attained: nothing lower exists
      result.message = fmt::format("f = -inf attained after {} boxes", result.boxes);
      return finish(BranchAndBoundStatus::Converged, -kInf);
    }
    if (!decision && result.upper - std::min(live_lower, discarded_lower) <= tolerance()) {
      result.message = fmt::format("converged after {} boxes", result.boxes);
      return finish(BranchAndBoundStatus::Converged, live_lower);
    }
    if (decision && top.lower > options.threshold) break;  // cannot happen (dropped on offer)
    if (result.boxes >= options.max_boxes) {
      result.message = fmt::format("box budget of {} exhausted", options.max_boxes);
      finish(BranchAndBoundStatus::BudgetExhausted, live_lower);
      keep_open();
      return result;
    }
    if (options.progress && result.boxes - last_progress >= options.progress_interval) {
      last_progress = result.boxes;
      options.progress(result.boxes, options.max_boxes);
    }
    // A round: the round_size boxes of smallest lower bound (fewer when the queue holds fewer or
    // a minimisation would prune the rest), each split in two; the children are bounded side by
    // side and then offered in order.
    children.clear();
    for (int k = 0; k < round_size && !queue.empty(); ++k) {
      const Entry e = queue.top();
      if (k > 0 && !decision && e.lower >= result.upper - tolerance()) break;
      queue.pop();
      const std::size_t s = e.slot;
      // The side of largest influence among those that may still be split, else the widest
      // side relative to the root box.
      int split = -1, widest_side = -1;
      double widest = 0.0, largest = 0.0;
      for (int j = 0; j < d; ++j) {
        const auto uj = static_cast<std::size_t>(j);
        if (root_width[uj] == 0.0) continue;
        const double rel = (hi_of(s)[j] - lo_of(s)[j]) / root_width[uj];
        if (rel > widest) { widest = rel; widest_side = j; }
        const double influence = influence_of(s)[j];
        if (rel >= options.min_relative_width && influence > largest) { largest = influence; split = j; }
      }
      if (split < 0) split = widest_side;
      if (split < 0 || widest < options.min_relative_width) {
        unsplittable = true;
        unsplittable_lower = std::min(unsplittable_lower, e.lower);
        free_slots.push_back(s);
        continue;
      }
      const std::size_t t = alloc();  // may reallocate the arena: take pointers afterwards
      std::copy(lo_of(s), lo_of(s) + 5 * d, lo_of(t));
      // Splits never cut a reduced side (its width is 0), so the full extent is cut alike.
      const double cut = 0.5 * lo_of(s)[split] + 0.5 * hi_of(s)[split];
      hi_of(s)[split] = cut;
      lo_of(t)[split] = cut;
      full_hi_of(s)[split] = cut;
      full_lo_of(t)[split] = cut;
      children.push_back(s);
      children.push_back(t);
    }
    evaluate_children();
    if (offer_children()) return result;
  }
  if (unsplittable) {
    result.message = fmt::format(
        "boxes at the rounding limit remain undecided (lower bound {:.3e}) after {} boxes", unsplittable_lower,
        result.boxes);
    return finish(decision ? BranchAndBoundStatus::Unresolved : BranchAndBoundStatus::Converged, kInf);
  }
  if (decision) {
    result.message = fmt::format("proved f > {} on the whole box with {} boxes", options.threshold, result.boxes);
    if (result.warm_started)
      result.message += fmt::format(", starting from the {} boxes of an earlier decision over a larger box that meet it",
                                    result.seeds);
    return finish(BranchAndBoundStatus::Proved, kInf);
  }
  result.message = fmt::format("converged after {} boxes (all boxes pruned)", result.boxes);
  return finish(BranchAndBoundStatus::Converged, kInf);
}

}  // namespace sjacert
