#pragma once
/// The one error type for bad user input (files, keys, sizes, values).
///
/// Its message always names where the problem is (file and key) and what is wrong with
/// the value, in one line, so that the command line can print it unchanged and exit 2.

#include <stdexcept>
#include <string>

namespace sjacert {

class InputError : public std::runtime_error {
 public:
  /// `where` is "file: key" (or just "key" / "option" when there is no file).
  InputError(const std::string& where, const std::string& what)
      : std::runtime_error(where.empty() ? what : where + ": " + what) {}

  /// A library option's value refused, "<option> = <value>: <constraint>" (fail_constraint with
  /// no file): `option` is the option's own name ("beta_margin"), kept apart so that a caller that
  /// set the option from something else (a command-line flag) can name that instead.
  static InputError option(const std::string& option, const std::string& rest) {
    InputError e("", option + rest);
    e.option_ = option;
    e.rest_ = rest;
    return e;
  }
  /// The option's name ("" for an error about a file or a key of one).
  const std::string& option_name() const { return option_; }
  /// The message after the option's name: " = <value>: <constraint>".
  const std::string& option_rest() const { return rest_; }

 private:
  std::string option_, rest_;
};

}  // namespace sjacert
