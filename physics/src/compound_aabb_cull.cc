#include "bigrasp/physics/internal/compound_aabb_cull.h"

#include <BulletCollision/BroadphaseCollision/btDispatcher.h>
#include <BulletCollision/CollisionDispatch/btCollisionObjectWrapper.h>
#include <BulletCollision/CollisionDispatch/btCompoundCollisionAlgorithm.h>
#include <BulletCollision/CollisionShapes/btCompoundShape.h>

#include <stdexcept>

#include "bigrasp/physics/internal/forwarding_algorithm.h"

namespace bigrasp::physics::internal {

namespace {

// The AABBs must be apart by this much along an axis (m): far above the rounding of Bullet's
// AABBs (~1e-17 m at hand sizes), so that no child AABB computed by Bullet can touch.
constexpr double kApartSlackM = 1e-9;

bool AabbsApart(const btCollisionObjectWrapper* body0, const btCollisionObjectWrapper* body1) {
  btVector3 min0, max0, min1, max1;
  body0->getCollisionShape()->getAabb(body0->getWorldTransform(), min0, max0);
  body1->getCollisionShape()->getAabb(body1->getWorldTransform(), min1, max1);
  for (int i = 0; i < 3; ++i) {
    if (min0[i] > max1[i] + kApartSlackM || min1[i] > max0[i] + kApartSlackM) return true;
  }
  return false;
}

class CompoundAabbCullAlgorithm : public ForwardingAlgorithm {
 public:
  // `compound_is_0`: the compound whose children Bullet's algorithm iterates is body0 (false
  // when Bullet swapped the pair: a non-compound first).
  CompoundAabbCullAlgorithm(const btCollisionAlgorithmConstructionInfo& info,
                            btCompoundCollisionAlgorithm* bullet, bool compound_is_0)
      : ForwardingAlgorithm(info, bullet), compound_(bullet), compound_is_0_(compound_is_0) {}

  void processCollision(const btCollisionObjectWrapper* body0,
                        const btCollisionObjectWrapper* body1, const btDispatcherInfo& info,
                        btManifoldResult* result) override {
    const auto* compound =
        static_cast<const btCompoundShape*>((compound_is_0_ ? body0 : body1)->getCollisionShape());
    if (called_ && compound->getUpdateRevision() == revision_ &&
        gCompoundChildShapePairCallback == nullptr && NoChildAlgorithms(*compound) &&
        AabbsApart(body0, body1)) {
      return;
    }
    called_ = true;
    revision_ = compound->getUpdateRevision();
    bullet().processCollision(body0, body1, info, result);
  }

 private:
  // After a call with the same revision, Bullet's algorithm holds one slot per child.
  bool NoChildAlgorithms(const btCompoundShape& compound) const {
    for (int i = 0; i < compound.getNumChildShapes(); ++i) {
      if (compound_->getChildAlgorithm(i) != nullptr) return false;
    }
    return true;
  }

  const btCompoundCollisionAlgorithm* compound_;  // bullet(), as what it is
  bool compound_is_0_;
  bool called_ = false;
  int revision_ = 0;
};

}  // namespace

CompoundAabbCullCreateFunc::CompoundAabbCullCreateFunc(btCollisionConfiguration* configuration)
    : configuration_(configuration) {
  if (configuration_ == nullptr) {
    throw std::invalid_argument("CompoundAabbCullCreateFunc: no collision configuration");
  }
}

btCollisionAlgorithm* CompoundAabbCullCreateFunc::CreateCollisionAlgorithm(
    btCollisionAlgorithmConstructionInfo& info, const btCollisionObjectWrapper* body0,
    const btCollisionObjectWrapper* body1) {
  const int type0 = body0->getCollisionShape()->getShapeType();
  const int type1 = body1->getCollisionShape()->getShapeType();
  btCollisionAlgorithm* algorithm = configuration_->getCollisionAlgorithmCreateFunc(type0, type1)
                                        ->CreateCollisionAlgorithm(info, body0, body1);
  // Bullet's compound algorithms (compound-compound derives from the compound one) iterate the
  // children of body0, or of body1 when only body1 is a compound. Two compounds with dynamic
  // AABB trees are the exception: their children's algorithms live elsewhere (a pair cache of
  // btCompoundCompoundCollisionAlgorithm), so that pair is left alone.
  auto* compound = dynamic_cast<btCompoundCollisionAlgorithm*>(algorithm);
  if (compound == nullptr) return algorithm;
  if (type0 == COMPOUND_SHAPE_PROXYTYPE && type1 == COMPOUND_SHAPE_PROXYTYPE &&
      static_cast<const btCompoundShape*>(body0->getCollisionShape())->getDynamicAabbTree() &&
      static_cast<const btCompoundShape*>(body1->getCollisionShape())->getDynamicAabbTree()) {
    return algorithm;
  }
  const bool compound_is_0 = type0 == COMPOUND_SHAPE_PROXYTYPE;
  void* memory = info.m_dispatcher1->allocateCollisionAlgorithm(sizeof(CompoundAabbCullAlgorithm));
  return new (memory) CompoundAabbCullAlgorithm(info, compound, compound_is_0);
}

}  // namespace bigrasp::physics::internal
