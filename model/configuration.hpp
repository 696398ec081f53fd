#pragma once
/// What one configuration (a preset, or one or more TOML files layered in order) describes:
/// the physical scenario and the settings of the runs made on it.

#include <map>
#include <set>
#include <string>
#include <vector>

#include "model/array_file.hpp"
#include "model/run_settings.hpp"
#include "model/scenario.hpp"

namespace sjacert {

struct Configuration {
  Scenario scenario;
  RunSettings run;
  /// The comment lines written directly above each key (and table header, key "[table]") in
  /// the source text, so that show-config can keep every source reference and ASSUMPTION
  /// marker.  Key: the dotted path ("gains.k_s"); "" holds the file's leading comment.
  std::map<std::string, std::string> comments;
  /// Keys that are valid but change nothing (an amplitude with reference.input.kind = "zero"),
  /// one line each naming the file, line and key; the command line prints them as warnings.
  std::vector<std::string> warnings;
  /// The arrays taken from files (`plant.A = { file = "plant.npz", name = "A" }`), with the
  /// SHA-256 of each file.
  std::vector<ArrayImport> imports;
  /// Keys whose comment is a note about the value itself (a preset's source note, or a note
  /// carried with a fingerprint that still matches): show-config writes the fingerprint of the
  /// value below such a note, and a reader that finds another value there drops the note (the
  /// value is then the user's).  "scenario.description" and "scenario.notes" are pinned to the
  /// model (plant and sja) instead.
  std::set<std::string> pinned_comments;
};

}  // namespace sjacert
