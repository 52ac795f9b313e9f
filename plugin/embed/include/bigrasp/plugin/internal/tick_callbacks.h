#pragma once
// Internal to bigrasp (the grasp controller and its tests). Bullet keeps the internal tick
// callbacks of a btDynamicsWorld in protected members and offers only setters. Chaining a
// callback the user already installed, and checking that a world is left as it was, needs to
// read them.

#include <BulletDynamics/Dynamics/btDynamicsWorld.h>

namespace bigrasp::plugin::internal {

/// The internal pre-tick callback of `world` (setInternalTickCallback(cb, info, true)), or null.
btInternalTickCallback InternalPreTickCallback(const btDynamicsWorld& world);

/// The internal (post-)tick callback of `world` (setInternalTickCallback(cb, info, false)), or
/// null.
btInternalTickCallback InternalPostTickCallback(const btDynamicsWorld& world);

}  // namespace bigrasp::plugin::internal
