#include "unfurl/daemon/candidate_catalogue.hpp"

#include <algorithm>

#include "unfurl/core/strings.hpp"

namespace unfurl::daemon {

Result<std::vector<garment::GarmentSpec>> load_candidates(
    const std::string& dir, const std::vector<std::string>& articles) {
  auto specs = garment::load_garment_dir(dir);
  if (!specs) return specs.error();
  if (articles.empty()) return specs;
  std::vector<garment::GarmentSpec> chosen;
  for (const std::string& id : articles) {
    auto it = std::find_if(specs->begin(), specs->end(), [&](const auto& s) { return s.id == id; });
    if (it == specs->end()) {
      std::string known;
      for (const auto& s : *specs) known += cat(known.empty() ? "" : ", ", s.id);
      return Error{cat("article '", id, "' is not in ", dir, " (there: ", known, ")")};
    }
    chosen.push_back(*it);
  }
  return chosen;
}

}  // namespace unfurl::daemon
