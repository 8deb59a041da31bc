#include "unfurl/daemon/placeholder_run_steps.hpp"

#include <algorithm>

#include "unfurl/core/strings.hpp"

namespace unfurl::daemon {
namespace {

Error not_plugged_in(const char* step) {
  return Error{cat(step,
                   ": not available — the estimator and planner are not plugged into "
                   "unfurld yet (RunSteps, daemon/run_steps.hpp)")};
}

}  // namespace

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

Status PlaceholderRunSteps::begin(const RunRequest& request, StepContext& ctx) {
  auto candidates = load_candidates(request.garments_dir, request.articles);
  if (!candidates) return candidates.error();
  ctx.progress(cat(candidates->size(), " candidate articles from ", request.garments_dir));
  std::lock_guard lock(mutex_);
  candidates_ = std::move(*candidates);
  return {};
}

Result<StepReport> PlaceholderRunSteps::pick_up(StepContext&) {
  return not_plugged_in("pick up");
}
Result<StepReport> PlaceholderRunSteps::lowest_point_regrasp(StepContext&, int) {
  return not_plugged_in("lowest-point regrasp");
}
Result<StepReport> PlaceholderRunSteps::measure_height(StepContext&) {
  return not_plugged_in("measure height");
}
Result<StepReport> PlaceholderRunSteps::two_point_view(StepContext&) {
  return not_plugged_in("two-point view");
}
Result<StepReport> PlaceholderRunSteps::identify(StepContext&) {
  return not_plugged_in("identify");
}
Result<StepReport> PlaceholderRunSteps::plan(StepContext&) {
  return not_plugged_in("plan");
}
Result<StepReport> PlaceholderRunSteps::reconfigure_step(StepContext&, int) {
  return not_plugged_in("reconfigure");
}

Status PlaceholderRunSteps::park(StepContext& ctx) {
  return rig_.park(config_.park_rad, config_.park_timeout_ms, [&] { ctx.check_in(); });
}

nlohmann::json PlaceholderRunSteps::belief(int) const {
  return nullptr;
}

}  // namespace unfurl::daemon
