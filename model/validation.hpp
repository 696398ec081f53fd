#pragma once
/// One-line messages for violated constraints, in one format:
///     "<where>: <key> = <value>: <constraint>"
/// where `where` names the file (or is empty for library options: the error then keeps the
/// option's name apart, InputError::option, so that the command line can name its flag instead).

#include <string>
#include <string_view>

namespace sjacert {

/// Largest magnitude accepted for any number read from a user's file (a scenario's matrices,
/// gains and states; a CSV cell).  Beyond it sums of products leave double range (or keep no
/// significant digit), and no physical model needs it.
inline constexpr double kMaxInputMagnitude = 1e12;

/// The shortest decimal that reads back as the same double ("0.1", "1e-07", "inf").
std::string format_value(double value);

/// Throws InputError(where, "<key> = <value>: <constraint>").
[[noreturn]] void fail_constraint(std::string_view where, std::string_view key, std::string_view value,
                                  std::string_view constraint);
[[noreturn]] void fail_constraint(std::string_view where, std::string_view key, double value,
                                  std::string_view constraint);

/// Each throws through fail_constraint when its constraint does not hold (NaN never holds).
void require_positive(std::string_view where, std::string_view key, double value);
void require_non_negative(std::string_view where, std::string_view key, double value);
void require_finite(std::string_view where, std::string_view key, double value);
void require_at_least(std::string_view where, std::string_view key, double value, double minimum);
/// lo < value ≤ hi with the given interval text, e.g. "must lie in (0, 1]".
void require_in(std::string_view where, std::string_view key, double value, double lo, double hi,
                std::string_view interval_text);

}  // namespace sjacert
