#include "dataset_h5.h"

namespace surf_reward::dataset_h5 {

std::string run_group(int r) { return "run_" + std::to_string(r); }
std::string episode_group(int64_t k) { return "episode_" + std::to_string(k); }

const std::vector<StateField>& state_fields() {
  using S = surf_msgs::SimState;
  static const std::vector<StateField> fields{
      {"qpos", &S::qpos},           {"qvel", &S::qvel},
      {"act", &S::act},             {"ctrl", &S::ctrl},
      {"qacc_warmstart", &S::qacc_warmstart}, {"qfrc_applied", &S::qfrc_applied},
      {"xfrc_applied", &S::xfrc_applied},     {"mocap_pos", &S::mocap_pos},
      {"mocap_quat", &S::mocap_quat},         {"userdata", &S::userdata},
      {"sensordata", &S::sensordata}};
  return fields;
}

}  // namespace surf_reward::dataset_h5
