#include "bigrasp/physics/simulation_world.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "bigrasp/gfo/internal/fail.h"
#include "bigrasp/physics/internal/bullet_eigen_conversions.h"
#include "bigrasp/physics/internal/compound_aabb_cull.h"
#include "bigrasp/physics/object_model.h"

namespace bigrasp::physics {

using bigrasp::internal::Fail;

namespace {

// Manifolds and collision algorithms preallocated per world.
constexpr int kPoolSize = 1024;

/// Bullet's broadphase filter (collision groups and masks), and no pair that Bullet's narrow
/// phase rejects in every step anyway: btCollisionDispatcher::needsCollision asks both colliders'
/// checkCollideWith, which for two links of one multibody is false without self-collision and,
/// with it, for a link and its ancestors (BT_MULTIBODYLINKFLAGS_DISABLE_ALL_PARENT_COLLISION, set
/// by the URDF loader). Such a pair never gets an algorithm or a manifold, but the dispatcher
/// visits it every step; a hand has about 60 of them. Decided when a pair first overlaps, like
/// the groups and masks.
class NoRejectedPairs : public btOverlapFilterCallback {
 public:
  bool needBroadphaseCollision(btBroadphaseProxy* proxy0,
                               btBroadphaseProxy* proxy1) const override {
    if ((proxy0->m_collisionFilterGroup & proxy1->m_collisionFilterMask) == 0 ||
        (proxy1->m_collisionFilterGroup & proxy0->m_collisionFilterMask) == 0) {
      return false;
    }
    const auto* a = static_cast<const btCollisionObject*>(proxy0->m_clientObject);
    const auto* b = static_cast<const btCollisionObject*>(proxy1->m_clientObject);
    return a->checkCollideWith(b) && b->checkCollideWith(a);
  }
};

}  // namespace

bool WorldOptions::IsValid(std::string* why) const {
  if (!(std::isfinite(time_step_s) && time_step_s > 0.0 && time_step_s <= 0.1)) {
    return Fail(why, "time_step_s must be in (0, 0.1] s");
  }
  if (solver_iterations < 1) return Fail(why, "solver_iterations must be >= 1");
  if (!gravity_W.allFinite()) return Fail(why, "gravity_W must be finite");
  if (!(contact_erp >= 0.0 && contact_erp <= 1.0))
    return Fail(why, "contact_erp must be in [0, 1]");
  if (!(constraint_erp >= 0.0 && constraint_erp <= 1.0)) {
    return Fail(why, "constraint_erp must be in [0, 1]");
  }
  if (!(least_squares_residual_threshold >= 0.0 &&
        std::isfinite(least_squares_residual_threshold))) {
    return Fail(why, "least_squares_residual_threshold must be >= 0");
  }
  return true;
}

SimulationWorld::SimulationWorld(const WorldOptions& options) : options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument("WorldOptions: " + why);
  // Bullet's default pools hold 4096 manifolds and 4096 collision algorithms (~10 MB that every
  // new world allocates and touches, a few ms: 5-7 % of a 2 s hold); a grasp scene has a few
  // hundred pairs. More than the pool holds comes from the heap, so the size changes no result.
  btDefaultCollisionConstructionInfo pools;
  pools.m_defaultMaxPersistentManifoldPoolSize = kPoolSize;
  pools.m_defaultMaxCollisionAlgorithmPoolSize = kPoolSize;
  collision_configuration_ = std::make_unique<btDefaultCollisionConfiguration>(pools);
  dispatcher_ = std::make_unique<btCollisionDispatcher>(collision_configuration_.get());
  // Fingertip spheres against the analytic ellipsoid: the exact closest point instead of GJK
  // (object_model.h, SphereEllipsoidCreateFunc); every other custom convex pair keeps Bullet's
  // convex-convex algorithm.
  sphere_ellipsoid_ = std::make_unique<SphereEllipsoidCreateFunc>(
      collision_configuration_->getCollisionAlgorithmCreateFunc(SPHERE_SHAPE_PROXYTYPE,
                                                                CUSTOM_CONVEX_SHAPE_TYPE));
  dispatcher_->registerCollisionCreateFunc(SPHERE_SHAPE_PROXYTYPE, CUSTOM_CONVEX_SHAPE_TYPE,
                                           sphere_ellipsoid_.get());
  dispatcher_->registerCollisionCreateFunc(CUSTOM_CONVEX_SHAPE_TYPE, SPHERE_SHAPE_PROXYTYPE,
                                           sphere_ellipsoid_.get());
  // Fingertip spheres against a mesh object: the exact closest point of the mesh (MeshHullShape,
  // SphereMeshCreateFunc); other convex hulls keep Bullet's algorithm.
  // The pieces of a decomposed mesh are plain convex hulls, which the same factory keeps away
  // from spheres.
  sphere_mesh_ = std::make_unique<SphereMeshCreateFunc>(
      collision_configuration_->getCollisionAlgorithmCreateFunc(SPHERE_SHAPE_PROXYTYPE,
                                                                CUSTOM_POLYHEDRAL_SHAPE_TYPE));
  for (const int type : {CUSTOM_POLYHEDRAL_SHAPE_TYPE, CONVEX_HULL_SHAPE_PROXYTYPE}) {
    dispatcher_->registerCollisionCreateFunc(SPHERE_SHAPE_PROXYTYPE, type, sphere_mesh_.get());
    dispatcher_->registerCollisionCreateFunc(type, SPHERE_SHAPE_PROXYTYPE, sphere_mesh_.get());
  }
  // Other convex colliders (hand-link boxes and cylinders) against a mesh object: Bullet's
  // algorithm, skipped while provably out of contact range (ConvexMeshHullCreateFunc).
  convex_mesh_ = std::make_unique<ConvexMeshHullCreateFunc>(collision_configuration_.get());
  for (const int type : {BOX_SHAPE_PROXYTYPE, CONVEX_HULL_SHAPE_PROXYTYPE, CAPSULE_SHAPE_PROXYTYPE,
                         CONE_SHAPE_PROXYTYPE, CYLINDER_SHAPE_PROXYTYPE}) {
    dispatcher_->registerCollisionCreateFunc(type, CUSTOM_POLYHEDRAL_SHAPE_TYPE,
                                             convex_mesh_.get());
    dispatcher_->registerCollisionCreateFunc(CUSTOM_POLYHEDRAL_SHAPE_TYPE, type,
                                             convex_mesh_.get());
  }
  // Compound colliders (every hand link): Bullet's algorithms, not called while they would
  // change nothing (internal/compound_aabb_cull.h).
  compound_cull_ =
      std::make_unique<internal::CompoundAabbCullCreateFunc>(collision_configuration_.get());
  for (int type = 0; type < MAX_BROADPHASE_COLLISION_TYPES; ++type) {
    dispatcher_->registerCollisionCreateFunc(COMPOUND_SHAPE_PROXYTYPE, type, compound_cull_.get());
    dispatcher_->registerCollisionCreateFunc(type, COMPOUND_SHAPE_PROXYTYPE, compound_cull_.get());
  }
  broadphase_ = std::make_unique<btDbvtBroadphase>();
  solver_ = std::make_unique<btMultiBodyConstraintSolver>();
  world_ = std::make_unique<btMultiBodyDynamicsWorld>(
      dispatcher_.get(), broadphase_.get(), solver_.get(), collision_configuration_.get());
  world_->setGravity(internal::ToBullet(options_.gravity_W));
  pair_filter_ = std::make_unique<NoRejectedPairs>();
  world_->getPairCache()->setOverlapFilterCallback(pair_filter_.get());
  // Islands stay split (Bullet's default). Bullet 3.24's unsplit path hands the solver the
  // count of typed constraints instead of multibody constraints, i.e. drops every joint limit
  // and motor; the loader instead gives every link a collider so that each multibody
  // constraint belongs to an island (see LoadUrdf).
  btContactSolverInfo& info = world_->getSolverInfo();
  info.m_numIterations = options_.solver_iterations;
  info.m_timeStep = options_.time_step_s;
  // Two tangent friction rows per contact. With the multibody solver, the implicit cone
  // (combined tangential impulse clamped to mu * normal impulse) is active only when
  // SOLVER_USE_2_FRICTION_DIRECTIONS is set and SOLVER_DISABLE_IMPLICIT_CONE_FRICTION is not.
  // Warm starting speeds convergence; SOLVER_RANDMIZE_ORDER stays off (bitwise determinism).
  // Tangent directions come from btPlaneSpace1 of the normal, not from the slip velocity.
  info.m_solverMode = SOLVER_USE_WARMSTARTING | SOLVER_SIMD | SOLVER_USE_2_FRICTION_DIRECTIONS |
                      SOLVER_DISABLE_VELOCITY_DEPENDENT_FRICTION_DIRECTION;
  if (options_.friction_model == FrictionModel::kPyramid) {
    info.m_solverMode |= SOLVER_DISABLE_IMPLICIT_CONE_FRICTION;
  }
  // Multibody contact rows take their Baumgarte factor from m_erp2 (Bullet has no split impulse
  // for btMultiBody); joint limits and, without split impulse, rigid-body contacts from m_erp.
  info.m_erp2 = options_.contact_erp;
  info.m_erp = options_.constraint_erp;
  info.m_splitImpulse = options_.split_impulse ? 1 : 0;
  info.m_globalCfm = 0.0;  // hard contacts and limits
  info.m_restitution = 0.0;
  info.m_leastSquaresResidualThreshold = options_.least_squares_residual_threshold;
  // Per-island iteration counts for LastStepSolverIterations (bit 1: record analytics).
  info.m_reportSolverAnalytics = 1;
}

SimulationWorld::~SimulationWorld() {
  // Ownership rule: owners remove their objects. Anything left would dangle after the world's
  // infrastructure is freed below (or the owner would later call into a dead world).
  const int left_bodies = NumMultiBodies();
  const int left_objects = NumCollisionObjects();
  const int left_constraints = NumMultiBodyConstraints() + world_->getNumConstraints();
  if (left_bodies + left_objects + left_constraints > 0) {
    std::fprintf(stderr,
                 "bigrasp::physics::SimulationWorld destroyed with %d multibodies, %d collision "
                 "objects and %d constraints still added; their owners must remove them first\n",
                 left_bodies, left_objects, left_constraints);
    assert(false && "SimulationWorld destroyed while objects are still in it");
  }
  world_.reset();
  pair_filter_.reset();
  solver_.reset();
  broadphase_.reset();
  dispatcher_.reset();
  sphere_ellipsoid_.reset();
  sphere_mesh_.reset();
  convex_mesh_.reset();
  compound_cull_.reset();
  collision_configuration_.reset();
}

void SimulationWorld::Step() {
  // maxSubSteps = 0: Bullet takes exactly one internal step of the given length (no fixed-step
  // accumulator, no motion-state interpolation).
  world_->stepSimulation(options_.time_step_s, 0, options_.time_step_s);
  ++num_steps_;
  world_->getAnalyticsData(analytics_);
  last_step_iterations_ = 0;
  for (int i = 0; i < analytics_.size(); ++i) {
    last_step_iterations_ = std::max(last_step_iterations_, analytics_[i].m_numIterationsUsed);
  }
}

void SimulationWorld::Step(int n) {
  for (int i = 0; i < n; ++i) Step();
}

void SimulationWorld::StepSubdivided(int substeps, const std::function<void()>& apply_forces) {
  if (substeps < 1) throw std::invalid_argument("SimulationWorld::StepSubdivided: substeps < 1");
  if (substeps == 1) {
    if (apply_forces) apply_forces();
    Step();
    return;
  }
  // The world's current error reductions (the options', or what an owner set, e.g. the friction
  // anchors' m_frictionERP) scaled to the substep, and restored after it.
  btContactSolverInfo& info = world_->getSolverInfo();
  const btScalar erp2 = info.m_erp2;
  const btScalar erp = info.m_erp;
  const btScalar friction_erp = info.m_frictionERP;
  info.m_erp2 = erp2 / substeps;
  info.m_erp = erp / substeps;
  info.m_frictionERP = friction_erp / substeps;
  const double h = options_.time_step_s / substeps;
  int iterations = 0;
  for (int k = 0; k < substeps; ++k) {
    if (apply_forces) apply_forces();
    world_->stepSimulation(h, 0, h);
    world_->getAnalyticsData(analytics_);
    for (int i = 0; i < analytics_.size(); ++i)
      iterations = std::max(iterations, analytics_[i].m_numIterationsUsed);
  }
  info.m_erp2 = erp2;
  info.m_erp = erp;
  info.m_frictionERP = friction_erp;
  ++num_steps_;
  last_step_iterations_ = iterations;
}

int SimulationWorld::NumMultiBodies() const { return world_->getNumMultibodies(); }
int SimulationWorld::NumCollisionObjects() const { return world_->getNumCollisionObjects(); }
int SimulationWorld::NumMultiBodyConstraints() const {
  return world_->getNumMultiBodyConstraints();
}
int SimulationWorld::NumRigidBodies() const { return world_->getNonStaticRigidBodies().size(); }

}  // namespace bigrasp::physics
