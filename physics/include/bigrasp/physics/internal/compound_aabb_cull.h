#pragma once
// Internal to bigrasp::physics (SimulationWorld registers it): not part of the public API.

#include <BulletCollision/CollisionDispatch/btCollisionConfiguration.h>
#include <BulletCollision/CollisionDispatch/btCollisionCreateFunc.h>

namespace bigrasp::physics::internal {

/// Bullet's collision algorithm for a pair with a btCompoundShape (compound-compound, or a
/// compound and any other shape), not called while calling it would change nothing.
///
/// Bullet pads every broadphase AABB by gContactBreakingThreshold (20 mm), so a hand's link
/// colliders (compounds) form hundreds of overlapping pairs whose real AABBs are apart. For each
/// of them, every step, Bullet's compound algorithm tests each child's AABB against the other
/// collider's, processes the children that overlap, and frees the child algorithms of those that
/// do not. Once it has freed them all, a later call with the two colliders' own AABBs apart
/// (each child's AABB lies inside its compound's) refreshes no manifold, processes no child and
/// frees nothing: that call is skipped. The same manifolds and points, bit for bit.
///
/// Register for (COMPOUND_SHAPE_PROXYTYPE, t) and (t, COMPOUND_SHAPE_PROXYTYPE) for every shape
/// type t; `configuration` gives Bullet's own algorithms and must outlive this object.
class CompoundAabbCullCreateFunc : public btCollisionAlgorithmCreateFunc {
 public:
  explicit CompoundAabbCullCreateFunc(btCollisionConfiguration* configuration);
  btCollisionAlgorithm* CreateCollisionAlgorithm(btCollisionAlgorithmConstructionInfo& info,
                                                 const btCollisionObjectWrapper* body0,
                                                 const btCollisionObjectWrapper* body1) override;

 private:
  btCollisionConfiguration* configuration_;
};

}  // namespace bigrasp::physics::internal
