#pragma once

#include <btBulletDynamicsCommon.h>

#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "bigrasp/physics/standard_gravity.h"

namespace bigrasp::physics {

/// How the multibody solver models Coulomb friction at a contact.
enum class FrictionModel {
  /// Two tangent directions whose combined impulse is clamped to the disc mu * f_n (Bullet's
  /// "implicit cone", the multibody solver's default). This is the cone the optimiser plans with.
  kImplicitCone,
  /// Two tangent directions, each clamped separately to mu * f_n (a pyramid that admits up to
  /// sqrt(2) mu * f_n along a diagonal). SOLVER_DISABLE_IMPLICIT_CONE_FRICTION.
  kPyramid,
};

/// Options of a SimulationWorld. Every solver setting that affects the result is here, so a run
/// is reproducible from its options alone.
struct WorldOptions {
  double time_step_s = 1e-3;    ///< fixed step (s); Step() advances exactly this much
  int solver_iterations = 100;  ///< sequential-impulse iterations per step
  Eigen::Vector3d gravity_W{0.0, 0.0, -kStandardGravity};  ///< gravity in world (m/s^2)
  FrictionModel friction_model = FrictionModel::kImplicitCone;
  /// Error reduction of contact penetration (Baumgarte, per step, dimensionless in [0, 1]).
  /// Multibody contacts are always corrected through the velocity (Bullet's split impulse applies
  /// to btRigidBody pairs only); erp2 is Bullet's contact ERP for that path.
  double contact_erp = 0.2;
  /// Error reduction of joint-limit and other multibody constraints (per step, in [0, 1]).
  double constraint_erp = 0.2;
  /// Split impulse for rigid-body contacts (btRigidBody vs btRigidBody or static); off by default
  /// so that every contact in the scene is resolved the same way (no positional pass).
  bool split_impulse = false;
  /// Residual below which the solver stops early; 0 runs all iterations (deterministic cost).
  double least_squares_residual_threshold = 0.0;

  bool IsValid(std::string* why) const;
};

/// A Bullet double-precision multibody world configured explicitly (see WorldOptions).
/// Trap: Bullet solves a multibody constraint (joint limit, motor) only inside the simulation
/// island of its links' colliders; one on links without any collider is silently never solved,
/// and turning island splitting off drops all of them (Bullet 3.24). Bodies that add such
/// constraints must give the links colliders (LoadUrdf does).
///
/// Pairs that Bullet's narrow phase rejects in every step (checkCollideWith: two links of one
/// multibody without self-collision, a link and its ancestors) never become broadphase pairs;
/// the filter keeps the collision groups and masks.
///
/// Ownership: the world owns only its Bullet infrastructure (collision configuration, dispatcher,
/// broadphase, constraint solver, dynamics world). Bodies, colliders and constraints are owned and
/// added/removed by their owners (e.g. ArticulatedBody::AddToWorld / RemoveFromWorld), which must
/// remove them before either they or the world are destroyed. The destructor checks that nothing
/// is left in the world; if something is, it reports it on stderr and asserts in debug builds
/// (it does not free objects it does not own).
class SimulationWorld {
 public:
  /// Throws std::invalid_argument if !options.IsValid().
  explicit SimulationWorld(const WorldOptions& options = WorldOptions());
  ~SimulationWorld();
  SimulationWorld(const SimulationWorld&) = delete;
  SimulationWorld& operator=(const SimulationWorld&) = delete;

  btMultiBodyDynamicsWorld& world() { return *world_; }
  const btMultiBodyDynamicsWorld& world() const { return *world_; }
  const WorldOptions& options() const { return options_; }

  /// One fixed step of options().time_step_s, no sub-stepping and no interpolation.
  /// Joint torques / forces added since the previous step are applied, then cleared by Bullet.
  void Step();
  /// Steps n times.
  void Step(int n);
  /// One step of options().time_step_s taken as `substeps` (>= 1) equal Bullet steps, with the
  /// contact and joint-limit error reduction of each scaled by 1 / substeps, so that a
  /// penetration is corrected at the same rate per second as by Step(). Bullet clears the applied
  /// joint torques and body forces after every one of its steps: `apply_forces` is called before
  /// each substep to apply them again (it may be empty). Counts as one step (num_steps, time_s);
  /// LastStepSolverIterations is the largest of the substeps'. substeps == 1 is Step() exactly.
  /// Throws std::invalid_argument for substeps < 1.
  void StepSubdivided(int substeps, const std::function<void()>& apply_forces);

  /// Simulated time since construction: num_steps() * time_step_s (s).
  double time_s() const { return static_cast<double>(num_steps_) * options_.time_step_s; }
  std::int64_t num_steps() const { return num_steps_; }

  /// Sequential-impulse iterations Bullet ran in the last Step(): the largest over that step's
  /// solver calls (one per batch of simulation islands), 0 when nothing was solved. Equals
  /// options().solver_iterations unless least_squares_residual_threshold ended a call early.
  int LastStepSolverIterations() const { return last_step_iterations_; }

  /// Number of objects of each kind still in the world (for ownership checks).
  int NumMultiBodies() const;
  int NumCollisionObjects() const;
  int NumMultiBodyConstraints() const;
  int NumRigidBodies() const;

 private:
  WorldOptions options_;
  std::unique_ptr<btDefaultCollisionConfiguration> collision_configuration_;
  std::unique_ptr<btCollisionAlgorithmCreateFunc> sphere_ellipsoid_;  // outlives dispatcher_
  std::unique_ptr<btCollisionAlgorithmCreateFunc> sphere_mesh_;       // outlives dispatcher_
  std::unique_ptr<btCollisionAlgorithmCreateFunc> convex_mesh_;       // outlives dispatcher_
  std::unique_ptr<btCollisionAlgorithmCreateFunc> compound_cull_;     // outlives dispatcher_
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  std::unique_ptr<btBroadphaseInterface> broadphase_;
  std::unique_ptr<btOverlapFilterCallback> pair_filter_;  // outlives world_
  std::unique_ptr<btMultiBodyConstraintSolver> solver_;
  std::unique_ptr<btMultiBodyDynamicsWorld> world_;
  std::int64_t num_steps_ = 0;
  int last_step_iterations_ = 0;
  btAlignedObjectArray<btSolverAnalyticsData> analytics_;  // reused by Step()
};

}  // namespace bigrasp::physics
