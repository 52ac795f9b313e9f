#pragma once
// Internal to bigrasp (the load sweep and `bigrasp validate`): the thread pool that runs
// independent jobs, each owning its own scene and Bullet world, on a few threads.

#include <functional>

namespace bigrasp::plugin::internal {

/// Calls body(i) once for every i in [0, count), on min(jobs, count) threads: the calling thread
/// and min(jobs, count) - 1 others, each taking the next unclaimed i. Returns when every call has
/// returned. Every i runs even when some calls throw; then the exception of the smallest such i
/// is rethrown here. jobs <= 1 runs everything on the calling thread, in order.
void ParallelFor(int count, int jobs, const std::function<void(int)>& body);

}  // namespace bigrasp::plugin::internal
