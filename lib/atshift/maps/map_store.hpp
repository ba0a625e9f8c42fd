#pragma once
// A shift map's directory on disk: what makes a map survive an interruption, and resumable.
//   DIR/chains/.lock             held (flock) by the one run that writes DIR, while its store lives
//   DIR/chains/grid.txt          the map's fingerprint (below)
//   DIR/chains/chain-<index>.txt the record of each finished chain (shift_map_table.hpp), written
//                                atomically as it comes in: an interrupted map loses only the
//                                chains that were being solved
//   DIR/map.csv, timings.csv, summary.json, plots/   the tables and pictures, written when every
//                                chain is done (reporting/shift_map_report.hpp), removed here
// A directory is a map's when it has chains/grid.txt: only then is anything in it removed or
// resumed (a DIR that names some other directory loses nothing but the files written in it).
// Why the lock: two runs on one directory (or the tasks of a launch that MPI did not join) would
// each write the whole map into it, and either's table could mix the other's records.
//
// The fingerprint: everything the table depends on, one item a line, as text. A resumed map
// takes the records on disk for results of its own grid, settings and input files, so --resume
// goes on only where grid.txt holds the same text as the run's fingerprint:
//   atshift-map-grid 3
//   powertrain <digest of the powertrain file's bytes>
//   gearbox <digest of the gearbox file's bytes>
//   intervals, max_iterations, time_budget, end, stages, continuation, load_limits
//   objectives <names in the request's order>
//   chain <index> <shift> <demand> <grade> <speeds...>   (one line per chain, the map's order)
// The solve times are not in it (they are not in the table either). Under MPI every rank builds
// it from its own files and command line, and rank 0 compares their digests with its own.
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "atshift/maps/map_chain_solver.hpp"
#include "atshift/maps/shift_map_grid.hpp"
#include "atshift/maps/shift_map_table.hpp"
#include "atshift/powertrain/powertrain.hpp"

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

/// A directory the store cannot use, or a resume it refuses, said in the store's terms; the
/// application knows which of its inputs asked for it (the CLI: --out, --resume).
class MapStoreError : public std::runtime_error {
 public:
  enum class About { Directory, Resume };
  MapStoreError(About about, const std::string& detail) : std::runtime_error(detail), about_(about) {}
  About about() const { return about_; }

 private:
  About about_;
};

class MapStore {
 public:
  /// Creates `directory` and its chains/ where they are missing and takes the lock: a
  /// MapStoreError about the directory when either cannot be created or another store (in this
  /// process or another) holds the lock. `objectives`: how many the map solves per speed.
  MapStore(std::string directory, Powertrain powertrain, std::vector<MapChain> chains, std::size_t objectives);
  ~MapStore();  ///< releases the lock
  MapStore(const MapStore&) = delete;
  MapStore& operator=(const MapStore&) = delete;

  enum class Start {
    NewMap,
    Resumed,
    NewMapWhereNothingToResume,  ///< a resume where the directory holds no map yet starts one
  };
  /// With `resume`, where chains/grid.txt exists: goes on only where it holds `fingerprint`
  /// (otherwise a MapStoreError about the resume), keeps every chain record that reads back
  /// whole and as its chain's (an InputError naming a record's file and line where a row holds a
  /// word the table does not write, decodeChainRecord), and removes the tables an earlier run
  /// left. Otherwise removes what an earlier map left (its records and tables) and writes
  /// grid.txt; a resume there refuses chain records without a grid.txt (MapStoreError about the
  /// resume: something is wrong with the directory). An InputError naming grid.txt when it
  /// cannot be read or is empty.
  Start begin(const std::string& fingerprint, bool resume);

  /// A finished chain's record: checked (it reads back, it is chain `chain`'s, with the chain's
  /// rows), written to chains/chain-<index>.txt atomically, and kept. Returns its rows.
  /// std::runtime_error for a record that is not one (a worker's bug, never the user's input).
  int keep(int chain, const std::string& record);

  const std::string& directory() const { return directory_; }
  const std::string& chainsDirectory() const { return chains_directory_; }
  const std::vector<MapChain>& chains() const { return chains_; }
  /// Per chain in the map's order: its record, where kept (read back on resume, or by keep).
  const std::vector<std::optional<MapChainRecord>>& records() const { return records_; }
  /// The chains without a record, in the map's order.
  std::vector<int> missingChains() const;
  int chainsKept() const;
  int rows() const;      ///< map.csv's rows when every chain is done
  int rowsKept() const;  ///< the rows of the records kept

 private:
  std::string recordPath(int chain) const;
  int rowsOf(int chain) const;
  void removeEarlierMap() const;
  void removeTables() const;

  std::string directory_, chains_directory_;
  Powertrain powertrain_;
  std::vector<MapChain> chains_;
  std::size_t objectives_;
  int lock_ = -1;
  std::vector<std::optional<MapChainRecord>> records_;
};

}  // namespace atshift
