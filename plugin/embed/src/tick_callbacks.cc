#include "bigrasp/plugin/internal/tick_callbacks.h"

namespace bigrasp::plugin::internal {
namespace {

// A protected member may be named through a derived class; the resulting pointer to member has
// type `btInternalTickCallback btDynamicsWorld::*` and applies to any btDynamicsWorld. No object
// of this class is ever made.
struct TickCallbackAccess : btDynamicsWorld {
  static constexpr btInternalTickCallback btDynamicsWorld::*kPreTick =
      &TickCallbackAccess::m_internalPreTickCallback;
  static constexpr btInternalTickCallback btDynamicsWorld::*kPostTick =
      &TickCallbackAccess::m_internalTickCallback;
};

}  // namespace

btInternalTickCallback InternalPreTickCallback(const btDynamicsWorld& world) {
  return world.*TickCallbackAccess::kPreTick;
}

btInternalTickCallback InternalPostTickCallback(const btDynamicsWorld& world) {
  return world.*TickCallbackAccess::kPostTick;
}

}  // namespace bigrasp::plugin::internal
