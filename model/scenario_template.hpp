#pragma once
/// A scenario that belongs to the user: `sjacert init --states N --arrays M`.
///
/// Every model value is a placeholder of the right shape that the reader accepts (a stable
/// diagonal A, an input matrix of rank n, unit gains, a 10 % box), marked PLACEHOLDER in its
/// comment; every run setting is its default.  Each key's comment is its description from
/// model/settings.hpp: what it means, its type, unit and range — nothing cites a source the user
/// did not give.

#include "model/configuration.hpp"

namespace sjacert {

/// Throws InputError naming `--states`/`--arrays` for n < 1, m < n (the allocation inverts
/// B_hat, which needs rank n) or sizes above 64.
Configuration scenario_template(int states, int arrays);

}  // namespace sjacert
