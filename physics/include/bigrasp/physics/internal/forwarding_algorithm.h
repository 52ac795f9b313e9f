#pragma once
// Internal to bigrasp::physics: the base of the collision algorithms that put a test in front
// of one of Bullet's own (ConvexMeshHullCreateFunc, internal::CompoundAabbCullCreateFunc).

#include <BulletCollision/BroadphaseCollision/btCollisionAlgorithm.h>
#include <BulletCollision/BroadphaseCollision/btDispatcher.h>

namespace bigrasp::physics::internal {

/// Owns a Bullet algorithm made from the dispatcher's pool and forwards to it what a subclass
/// does not decide itself: the time of impact and the manifolds. The subclass's processCollision
/// chooses when to call bullet().
class ForwardingAlgorithm : public btCollisionAlgorithm {
 public:
  ForwardingAlgorithm(const btCollisionAlgorithmConstructionInfo& info,
                      btCollisionAlgorithm* bullet)
      : btCollisionAlgorithm(info), bullet_(bullet) {}
  ~ForwardingAlgorithm() override {
    bullet_->~btCollisionAlgorithm();
    m_dispatcher->freeCollisionAlgorithm(bullet_);
  }
  ForwardingAlgorithm(const ForwardingAlgorithm&) = delete;
  ForwardingAlgorithm& operator=(const ForwardingAlgorithm&) = delete;

  btScalar calculateTimeOfImpact(btCollisionObject* body0, btCollisionObject* body1,
                                 const btDispatcherInfo& info, btManifoldResult* result) override {
    return bullet_->calculateTimeOfImpact(body0, body1, info, result);
  }
  void getAllContactManifolds(btManifoldArray& manifolds) override {
    bullet_->getAllContactManifolds(manifolds);
  }

 protected:
  btCollisionAlgorithm& bullet() const { return *bullet_; }

 private:
  btCollisionAlgorithm* bullet_;
};

}  // namespace bigrasp::physics::internal
