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
};

}  // namespace sjacert
