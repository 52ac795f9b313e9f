#include "bigrasp/plugin/internal/hold_scene_pool.h"

namespace bigrasp::plugin::internal {

HoldScenePool::HoldScenePool(const physics::SceneSpec& spec,
                             const physics::GraspProblemOptions& problem_options,
                             const physics::HoldScene* first)
    : spec_(spec), problem_options_(problem_options) {
  if (first != nullptr) {
    free_.push_back(first);
    model_ = first;
    num_copies_ = 1;
  }
}

HoldScenePool::Lease::~Lease() { pool_->Release(scene_); }

std::unique_ptr<HoldScenePool::Lease> HoldScenePool::Acquire() {
  const physics::HoldScene* model = nullptr;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!free_.empty()) {
      const physics::HoldScene* scene = free_.back();
      free_.pop_back();
      return std::make_unique<Lease>(*this, *scene);
    }
    model = model_;
  }
  std::unique_ptr<Copy> copy;
  if (model != nullptr) {
    copy = Twin(*model);
  } else {
    copy = std::make_unique<Copy>();
    copy->scene = physics::BuildGraspScene(spec_);
    copy->hold = std::make_unique<physics::HoldScene>(
        physics::MakeHoldScene(*copy->scene, problem_options_));
  }
  const physics::HoldScene* scene = copy->hold.get();
  std::lock_guard<std::mutex> lock(mutex_);
  if (model_ == nullptr) model_ = scene;
  built_.push_back(std::move(copy));
  ++num_copies_;
  return std::make_unique<Lease>(*this, *scene);
}

std::unique_ptr<HoldScenePool::Copy> HoldScenePool::Twin(const physics::HoldScene& model) const {
  auto copy = std::make_unique<Copy>();
  copy->hold = std::make_unique<physics::HoldScene>(model);
  for (size_t h = 0; h < model.hands.size(); ++h) {
    copy->hands.push_back(physics::LoadSceneHand(spec_, static_cast<int>(h)));
    copy->hands.back()->SetJointPositions(model.hands[h].q0);
    copy->hold->hands[h].body = copy->hands.back().get();
  }
  return copy;
}

int HoldScenePool::num_copies() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return num_copies_;
}

void HoldScenePool::Release(const physics::HoldScene* scene) {
  std::lock_guard<std::mutex> lock(mutex_);
  free_.push_back(scene);
}

}  // namespace bigrasp::plugin::internal
