#include "bigrasp/plugin/grasp_controller.h"
#include "bigrasp/plugin/scenario.h"

namespace bigrasp::plugin {

void ApplyTo(const Scenario& scenario, ControllerOptions* options) {
  // The validator's reading of the block, so that both mean the same by every key.
  physics::ValidatorOptions v;
  v.mode = options->mode;
  ApplyTo(scenario, &v);
  const ScenarioValidate& block = scenario.validate;
  options->mode = v.mode;
  if (block.kp || block.kd) {
    physics::JointGains gains = options->gains ? *options->gains : v.gains();
    if (block.kp) gains.kp = *block.kp;
    if (block.kd) gains.kd = *block.kd;
    options->gains = gains;
  }
  if (block.settle_s) options->settle_s = *block.settle_s;
  if (block.impedance_law) options->impedance_law = v.impedance_law;
  if (block.max_translation_mm || block.max_rotation_deg || block.allow_contact_loss) {
    options->drop_thresholds = v.thresholds;
  }
  scenario.solve.planning.ApplyTo(&options->planning);
  options->solve.method = v.solve.method;
  options->solve.cost = v.solve.cost;
}

}  // namespace bigrasp::plugin
