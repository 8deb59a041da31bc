// The candidate articles of a run: the garment specs of a catalogue directory, restricted to the
// ids the client asked for.
#pragma once

#include <string>
#include <vector>

#include "unfurl/core/result.hpp"
#include "unfurl/garment/garment_spec.hpp"

namespace unfurl::daemon {

// The specs of `dir` restricted to `articles` (all when empty); an unknown id is an error that
// lists the known ones. Shared by the control handler (to refuse a bad start at once) and the
// run steps.
Result<std::vector<garment::GarmentSpec>> load_candidates(const std::string& dir,
                                                          const std::vector<std::string>& articles);

}  // namespace unfurl::daemon
