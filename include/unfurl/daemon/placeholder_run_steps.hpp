// The RunSteps unfurld runs until the estimator (§IV) and planner (§VI) are plugged in: begin()
// loads and checks the candidate catalogue, park() really parks the arms, and every other step
// fails the run before anything moves, saying what is missing. The real implementation replaces
// it in tools/unfurld.cpp (one line).
#pragma once

#include <mutex>
#include <vector>

#include "unfurl/daemon/daemon_config.hpp"
#include "unfurl/daemon/hardware_rig.hpp"
#include "unfurl/daemon/run_steps.hpp"
#include "unfurl/garment/garment_spec.hpp"

namespace unfurl::daemon {

// The specs of `dir` restricted to `articles` (all when empty); an unknown id is an error that
// lists the known ones. Shared by the control handler (to refuse a bad start at once) and the
// steps.
Result<std::vector<garment::GarmentSpec>> load_candidates(const std::string& dir,
                                                          const std::vector<std::string>& articles);

class PlaceholderRunSteps final : public RunSteps {
 public:
  PlaceholderRunSteps(HardwareRig& rig, const DaemonConfig& config) : rig_(rig), config_(config) {}

  Status begin(const RunRequest& request, StepContext& ctx) override;
  Result<StepReport> pick_up(StepContext& ctx) override;
  Result<StepReport> lowest_point_regrasp(StepContext& ctx, int index) override;
  Result<StepReport> measure_height(StepContext& ctx) override;
  Result<StepReport> two_point_view(StepContext& ctx) override;
  Result<StepReport> identify(StepContext& ctx) override;
  Result<StepReport> plan(StepContext& ctx) override;
  Result<StepReport> reconfigure_step(StepContext& ctx, int index) override;
  Status park(StepContext& ctx) override;
  nlohmann::json belief(int top) const override;
  nlohmann::json plan_summary() const override { return nullptr; }

 private:
  HardwareRig& rig_;
  const DaemonConfig& config_;
  mutable std::mutex mutex_;
  std::vector<garment::GarmentSpec> candidates_;
};

}  // namespace unfurl::daemon
