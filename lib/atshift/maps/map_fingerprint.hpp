#pragma once
// A map's fingerprint: everything its table depends on, one item a line, as text. A map keeps it
// in chains/grid.txt (map_store.hpp), and --resume goes on only where the fingerprint of the run
// is the same text, so that records of another grid, other settings or edited input files never
// stand in one table. What it holds:
//   atshift-map-grid 3
//   powertrain <digest of the powertrain file's bytes>
//   gearbox <digest of the gearbox file's bytes>
//   intervals, max_iterations, time_budget, end, stages, continuation, load_limits
//   objectives <names in the request's order>
//   chain <index> <shift> <demand> <grade> <speeds...>   (one line per chain, the map's order)
// The solve times are not in it (they are not in the table either). Under MPI every rank builds
// it from its own files and command line, and rank 0 compares their digests with its own.
#include <string>
#include <vector>

#include "atshift/maps/map_chain_solver.hpp"
#include "atshift/maps/shift_map_grid.hpp"

namespace atshift {

/// 64-bit FNV-1a of `text`, 16 hexadecimal digits: the fingerprint's record of a file, and the
/// digest of a whole fingerprint that the ranks compare. Not a cryptographic hash: it tells an
/// edited file from the one a map started with, not a forgery.
std::string mapDigest(const std::string& text);

/// The fingerprint of the map of `chains`, solved for `objectives` with `options` by
/// `powertrain` (`load_limits`: with the files' load limits, false where they were dropped).
/// Reads the powertrain's and the gearbox's files for their digests: an InputError naming a file
/// that cannot be read.
std::string mapFingerprint(const Powertrain& powertrain, const std::vector<MapChain>& chains,
                           const std::vector<MapObjective>& objectives, const MapSolveOptions& options,
                           bool load_limits);

}  // namespace atshift
