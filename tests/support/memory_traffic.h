#pragma once
// The memory-bandwidth bound of the deformation pass, shared by bench_engine (docs/perf.md) and the
// GPU speed smoke test: the bytes the pass must move divided by a memcpy bandwidth measured in the
// same run, so the bound follows the machine it is measured on.
#include <vector>

#include "persona/engine/avatar_asset.h"

namespace persona::test {

// memcpy bandwidth in bytes/s over a 256 MiB copy, counting the bytes read plus the bytes written
// (median of `iterations`).
double memcpy_bandwidth(int iterations);

// Bytes the deformation pass moves in the engine's layout (engine/gpu/gpu_avatar.h): base position
// + normal read (2 x 16 B per vertex), position + normal written (32 B), skin data (32 B) when
// skinned, and for each active target the 64-vertex chunks whose deltas are not all zero (16 B per
// vertex for positions, 16 B for normals).
double deform_pass_bytes(const AvatarAsset& asset, const std::vector<int>& active_targets);

}  // namespace persona::test
