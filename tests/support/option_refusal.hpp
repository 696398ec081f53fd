#pragma once
/// The check of an options structure's own validation: a field given a value outside its range
/// is refused by an InputError that names that field (InputError::option_name), which is what
/// the command line turns into the flag's name.

#include <functional>
#include <string>

#include <catch2/catch.hpp>

#include "model/input_error.hpp"

namespace sjacert::testing {

/// `field` refused when `spoil` is applied to the defaults, named by its own name.
template <class Options>
void refused(const std::string& field, const std::function<void(Options&)>& spoil) {
  Options o;
  spoil(o);
  INFO(field);
  try {
    o.validate();
    FAIL("accepted");
  } catch (const InputError& e) {
    CHECK(e.option_name() == field);
    CHECK(std::string(e.what()).rfind(field + " = ", 0) == 0);
  }
}

}  // namespace sjacert::testing
