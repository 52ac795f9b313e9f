#pragma once
// Internal to bigrasp (`bigrasp validate` and the load sweep): copies of one scenario's grasp
// scene, so that several threads can hold its plans at the same time. A HoldScene's hands are
// in one Bullet world at a time, so each thread needs its own. The first copy is a whole
// BuildGraspScene; later ones reload only the hands (LoadSceneHand) at the first one's grasp
// configuration and share its object model, problem and contacts, which a hold only reads (the
// object's Bullet shapes and exact query are const and safe to share between threads). Every
// copy gives the same hold reports bit for bit.

#include <memory>
#include <mutex>
#include <vector>

#include "bigrasp/physics/grasp_scene.h"
#include "bigrasp/physics/validator.h"

namespace bigrasp::plugin::internal {

class HoldScenePool {
 public:
  /// `first`, if given, is a scene the caller built from `spec` (borrowed, must outlive the
  /// pool); copies are built from `spec` with `problem_options` when a thread asks while every
  /// copy is in use.
  HoldScenePool(const physics::SceneSpec& spec, const physics::GraspProblemOptions& problem_options,
                const physics::HoldScene* first = nullptr);
  HoldScenePool(const HoldScenePool&) = delete;
  HoldScenePool& operator=(const HoldScenePool&) = delete;

  /// A copy for one thread's exclusive use until the lease ends.
  class Lease {
   public:
    Lease(HoldScenePool& pool, const physics::HoldScene& scene) : pool_(&pool), scene_(&scene) {}
    ~Lease();
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    const physics::HoldScene& scene() const { return *scene_; }

   private:
    HoldScenePool* pool_;
    const physics::HoldScene* scene_;
  };

  /// A free copy, built first if there is none (outside the lock). Throws what BuildGraspScene
  /// throws.
  std::unique_ptr<Lease> Acquire();
  /// Copies in the pool: the ones built and the caller's.
  int num_copies() const;

 private:
  struct Copy {
    std::unique_ptr<physics::GraspScene> scene;  // the first copy built here, or none
    std::vector<std::unique_ptr<physics::ArticulatedBody>> hands;  // a later copy's own hands
    std::unique_ptr<physics::HoldScene> hold;
  };
  // A copy of `model`'s scene with hands of its own.
  std::unique_ptr<Copy> Twin(const physics::HoldScene& model) const;
  void Release(const physics::HoldScene* scene);

  physics::SceneSpec spec_;
  physics::GraspProblemOptions problem_options_;
  mutable std::mutex mutex_;
  std::vector<const physics::HoldScene*> free_;
  const physics::HoldScene* model_ = nullptr;  // the first copy: the caller's or built here
  std::vector<std::unique_ptr<Copy>> built_;
  int num_copies_ = 0;
};

}  // namespace bigrasp::plugin::internal
