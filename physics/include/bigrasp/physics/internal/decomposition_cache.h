#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "bigrasp/physics/triangle_mesh.h"

namespace bigrasp::physics::internal {

// The on-disk cache of convex decompositions. Each entry is one file named by its key (a hash
// of the mesh and the decomposition options): a header (magic, key, payload size, payload
// checksum) and the pieces. Writers write a unique temporary file in the same directory, fsync
// it and rename it over the entry, so that readers see a whole entry or none; readers refuse an
// entry whose size, key or checksum does not match.

// $BIGRASP_CACHE_DIR, else $XDG_CACHE_HOME/bigrasp, else $HOME/.cache/bigrasp (the first that
// is set and not empty); empty when none is.
std::string DecompositionCacheDir();

// The file of entry `key` in `dir`.
std::string DecompositionCachePath(const std::string& dir, std::uint64_t key);

// The pieces of entry `key`; nullopt when it is absent or not whole and valid.
std::optional<std::vector<TriangleMesh>> ReadCachedDecomposition(const std::string& dir,
                                                                 std::uint64_t key);

// Writes entry `key` (creating `dir` if needed). False, with the reason in *why, when the
// directory or the file cannot be written.
bool WriteCachedDecomposition(const std::string& dir, std::uint64_t key,
                              const std::vector<TriangleMesh>& pieces, std::string* why);

}  // namespace bigrasp::physics::internal

namespace bigrasp::physics::internal {

// Set by tests: the next DecomposeConvex first empties the in-memory cache, so that it reads
// the disk cache or computes.
extern bool forget_decompositions_in_memory;

}  // namespace bigrasp::physics::internal
