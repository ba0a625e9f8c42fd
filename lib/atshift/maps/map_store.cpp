#include "atshift/maps/map_store.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

#include "atshift/core/input_error.hpp"
#include "atshift/io/atomic_file.hpp"
#include "atshift/io/json_writer.hpp"

namespace atshift {

std::string mapDigest(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (char c : text) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  char hex[20];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

namespace {

/// A file's bytes, "" when it cannot be read.
std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// mapDigest of a file's bytes, so that --resume refuses a map whose inputs have changed.
std::string fileDigest(const std::string& path) {
  if (!std::ifstream(path, std::ios::binary)) throw InputError(path, 0, "", "cannot read the file for the map's fingerprint");
  return mapDigest(readFile(path));
}

/// The policy as --stages names it (the fingerprint has always held the option's text).
const char* stagesName(StagePolicy stages) {
  return stages == StagePolicy::Auto ? "auto" : stages == StagePolicy::Never ? "never" : "always";
}

void makeDirectory(const std::string& path) {
  if (::mkdir(path.c_str(), 0755) != 0 && errno != EEXIST)
    throw MapStoreError(MapStoreError::About::Directory, "cannot create directory '" + path + "'");
}

}  // namespace

std::string mapFingerprint(const Powertrain& pt, const std::vector<MapChain>& chains,
                           const std::vector<MapObjective>& objectives, const MapSolveOptions& options,
                           bool load_limits) {
  const ShiftSolveOptions& shift = options.shift;
  std::ostringstream f;
  f << "atshift-map-grid 3\npowertrain " << fileDigest(pt.source_file) << "\ngearbox " << fileDigest(pt.gearbox_file)
    << "\nintervals " << shift.intervals << "\nmax_iterations " << shift.ipopt.max_iterations << "\ntime_budget "
    << JsonWriter::number(shift.time_budget) << "\nend " << toString(shift.end) << "\nstages " << stagesName(shift.stages)
    << "\ncontinuation " << (options.continuation ? "on" : "off") << "\nload_limits " << (load_limits ? "on" : "off")
    << "\nobjectives";
  for (MapObjective m : objectives) f << ' ' << toString(m);
  f << '\n';
  for (const MapChain& c : chains) {
    f << "chain " << c.index << ' ' << shiftLabel(pt, c.shift) << ' ' << demandLabel(c.pedal) << ' '
      << JsonWriter::number(c.grade_percent);
    for (double v : c.speeds) f << ' ' << JsonWriter::number(v);
    f << '\n';
  }
  return f.str();
}

MapStore::MapStore(std::string directory, Powertrain powertrain, std::vector<MapChain> chains, std::size_t objectives)
    : directory_(std::move(directory)),
      chains_directory_(directory_ + "/chains"),
      powertrain_(std::move(powertrain)),
      chains_(std::move(chains)),
      objectives_(objectives),
      records_(chains_.size()) {
  makeDirectory(directory_);
  makeDirectory(chains_directory_);
  // The descriptor stays open, and the lock held, while the store lives (its forked workers share
  // the descriptor, and so the lock).
  lock_ = ::open((chains_directory_ + "/.lock").c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
  if (lock_ < 0 || ::flock(lock_, LOCK_EX | LOCK_NB) != 0) {
    if (lock_ >= 0) ::close(lock_);
    throw MapStoreError(MapStoreError::About::Directory,
                        "another map is writing to '" + directory_ + "' (chains/.lock is held)");
  }
}

MapStore::~MapStore() { ::close(lock_); }

std::string MapStore::recordPath(int chain) const {
  char name[32];
  std::snprintf(name, sizeof name, "/chain-%05d.txt", chain);
  return chains_directory_ + name;
}

int MapStore::rowsOf(int chain) const { return mapRowCount(chains_[static_cast<std::size_t>(chain)], objectives_); }

void MapStore::removeTables() const {
  for (const char* name : {"map.csv", "timings.csv", "summary.json"}) std::remove((directory_ + "/" + name).c_str());
  std::filesystem::remove_all(directory_ + "/plots");
}

void MapStore::removeEarlierMap() const {
  if (DIR* d = ::opendir(chains_directory_.c_str())) {
    while (const dirent* e = ::readdir(d)) {
      const std::string name = e->d_name;
      if (name.rfind("chain-", 0) == 0 || name == "grid.txt" || name.find(".partial-") != std::string::npos)
        std::remove((chains_directory_ + "/" + name).c_str());
    }
    ::closedir(d);
  }
  removeTables();
}

MapStore::Start MapStore::begin(const std::string& fingerprint, bool resume) {
  const std::string grid_path = chains_directory_ + "/grid.txt";
  const bool has_grid = std::filesystem::exists(grid_path);
  const std::string earlier = has_grid ? readFile(grid_path) : std::string();
  if (has_grid && earlier.empty()) throw InputError(grid_path, 0, "", "cannot read the map's grid (or it is empty)");
  if (resume && has_grid) {
    if (earlier != fingerprint)
      throw MapStoreError(MapStoreError::About::Resume,
                          "'" + directory_ +
                              "' holds a map of another grid, settings or input files; run without --resume to start "
                              "it afresh");
    for (const MapChain& c : chains_) {
      const std::string path = recordPath(c.index);
      std::optional<MapChainRecord> r = decodeChainRecord(powertrain_, readFile(path), path);
      if (r && r->chain == c.index && static_cast<int>(r->rows.size()) == rowsOf(c.index))
        records_[static_cast<std::size_t>(c.index)] = std::move(r);
    }
    removeTables();
    return Start::Resumed;
  }
  if (resume) {
    // A resume where there is no map yet starts one (a batch job's script can always resume),
    // unless chain records without their grid say that something is wrong.
    for (const auto& e : std::filesystem::directory_iterator(chains_directory_))
      if (e.path().filename().string().rfind("chain-", 0) == 0)
        throw MapStoreError(MapStoreError::About::Resume,
                            "'" + chains_directory_ + "' holds chain records but no grid.txt");
  }
  if (has_grid) removeEarlierMap();
  writeFileAtomically(grid_path, fingerprint);
  return resume ? Start::NewMapWhereNothingToResume : Start::NewMap;
}

int MapStore::keep(int chain, const std::string& record) {
  const std::string malformed = "map: a worker returned a malformed record for chain " + std::to_string(chain);
  std::optional<MapChainRecord> r;
  try {
    if (chain >= 0 && chain < static_cast<int>(chains_.size()))
      r = decodeChainRecord(powertrain_, record, "the worker's record");
  } catch (const InputError& e) {  // a word the table does not write: the worker's bug too
    throw std::runtime_error(malformed + " (" + e.what() + ")");
  }
  if (!r || r->chain != chain || static_cast<int>(r->rows.size()) != rowsOf(chain)) throw std::runtime_error(malformed);
  writeFileAtomically(recordPath(chain), record);
  const int rows = static_cast<int>(r->rows.size());
  records_[static_cast<std::size_t>(chain)] = std::move(r);
  return rows;
}

std::vector<int> MapStore::missingChains() const {
  std::vector<int> missing;
  for (const MapChain& c : chains_)
    if (!records_[static_cast<std::size_t>(c.index)]) missing.push_back(c.index);
  return missing;
}

int MapStore::chainsKept() const {
  int kept = 0;
  for (const auto& r : records_) kept += r ? 1 : 0;
  return kept;
}

int MapStore::rows() const {
  int rows = 0;
  for (const MapChain& c : chains_) rows += rowsOf(c.index);
  return rows;
}

int MapStore::rowsKept() const {
  int rows = 0;
  for (const MapChain& c : chains_)
    if (records_[static_cast<std::size_t>(c.index)]) rows += rowsOf(c.index);
  return rows;
}

}  // namespace atshift
