// The headline benchmark (issue 5): how to solve a locked set's reduced KKT system (17)–(18),
//
//     [ I_r  K_r ] [ dw_r/dt ]   [ kappa_r·T ]
//     [ K_r'  0  ] [    F    ] = [     0     ],
//
// for every locked set (every gear's, every upshift's inertia phase's) of every gearbox file
// and for synthetic planetary chains (synthetic_gearbox.hpp) of growing size. Each method goes from
// the torque vector T to [dw_r/dt; F] (and, where ReducedGearbox::solve does, the body accelerations):
//
//   ldl_solve           (a) SuiteSparse LDL' under CAMD, factorised once (ReducedGearbox, SparseLdl)
//   ldl_refactor_solve  (b) numeric refactorisation before every solve
//   dense_ldlt_solve    (c) Eigen LDLT of the dense KKT matrix, factorised once
//   schur_llt_solve     (c) Eigen LLT of the dense Schur complement S = K_r'·I_r⁻¹·K_r:
//                           S·F = K_r'·I_r⁻¹·b, a = I_r⁻¹·(b − K_r·F) (K_r products sparse)
//   map_solve           (d) precomputed dense map from the free torques (ReducedGearbox, DenseMap)
//   auto_solve              ReducedGearbox with KktSolveMethod::Automatic (the choice it makes is
//                           the counter auto_is_dense_map)
//   *_solve_full            (a), (d) and automatic with every free torque nonzero: the worst
//                           case of the zero-skipping kernels, which the automatic rule uses
// the set-up costs
//   symbolic, numeric, dense_ldlt_factor, schur_llt_factor, map_build
// and 100 right-hand sides at once (100 time nodes of a transcription):
//   batch_ldl, batch_dense_ldlt, batch_schur_llt, batch_map.
//
// Inputs are realistic and varied: the turbine torque, the final-drive load and the slipping
// elements' torques are drawn at random (a pool of 128 vectors, cycled, so that no result can
// be reused); open elements carry zero torque; locked elements' entries hold 1e6, which every
// method must ignore. Counters: kkt_size = r+m, rhs_per_iter (ns per solve = time /
// rhs_per_iter), heap_allocs_per_iter (malloc calls inside the timed loop), factor_nnz,
// free_torques, n_sets (synthetic chains; 0 for gearbox files), auto_is_dense_map.
//
// Fixtures: one shared fixture per locked set (reduced gearboxes, data, inputs, and lazily the
// dense factorisations), built outside the timed loops and kept while that set's benchmarks run
// (they are registered consecutively), then replaced by the next set's. benchmark::Fixture
// would rebuild everything for every run; for the 2000-set chain the dense factorisation
// alone takes seconds.
//
// Synthetic chains: one gear (the first) and one upshift (1-2) per size; all gears of a chain
// have the same structure. Sizes n = 1..2000, the small ones densely spaced to place the
// crossover between dense and sparse.

#include <benchmark/benchmark.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "atshift/gearbox/gear_table.hpp"
#include "atshift/gearbox/gearbox_assembly.hpp"
#include "atshift/formats/gearbox_loader.hpp"
#include "atshift/gearbox/reduced_gearbox.hpp"
#include "atshift/numerics/sparse_ldl.hpp"
#include "atshift/gearbox/synthetic_gearbox.hpp"
#include "support/allocation_counter.hpp"

namespace atshift::bench {
namespace {

constexpr int kPool = 128;        // torque vectors cycled through by the single-rhs benchmarks
constexpr int kBatch = 100;       // right-hand sides per batched iteration
constexpr int kBatchPool = 4;     // batches cycled through
const std::vector<int> kChainSizes = {1, 2, 3, 5, 8, 10, 14, 20, 30, 40, 50, 70, 100, 200, 500, 2000};

struct LockedSetCase {
  std::string box;    // gearbox file stem, or "chain<n>"
  std::string label;  // the locked set: "gear1", "shift1-2"
  int n_sets = 0;     // synthetic chains only
  std::shared_ptr<const Gearbox> gearbox;
  std::shared_ptr<const GearboxAssembly> assembly;
  std::vector<int> locked;
  std::vector<int> slipping;
};

std::vector<LockedSetCase> allLockedSets() {
  std::vector<LockedSetCase> cases;
  const auto addBox = [&](const std::string& label, int n_sets, Gearbox box, bool every_set) {
    auto gearbox = std::make_shared<const Gearbox>(std::move(box));
    auto assembly = std::make_shared<const GearboxAssembly>(assembleGearbox(*gearbox));
    std::vector<Shift> shifts;
    if (every_set) {
      shifts = buildGearTable(*gearbox, *assembly).upshifts;
    } else {
      shifts.push_back(makeShift(*gearbox, 0, 1));  // no dense kinematics for big chains
    }
    const int gears = every_set ? gearbox->numGears() : 1;
    for (int g = 0; g < gears; ++g)
      cases.push_back({label, "gear" + gearbox->gears[g].name, n_sets, gearbox, assembly,
                       gearbox->gears[g].engaged, {}});
    for (const Shift& shift : shifts) {
      std::vector<int> slipping = shift.off_going;
      slipping.insert(slipping.end(), shift.on_coming.begin(), shift.on_coming.end());
      cases.push_back({label, "shift" + gearbox->gears[shift.from].name + "-" + gearbox->gears[shift.to].name,
                       n_sets, gearbox, assembly, shift.locked, slipping});
    }
  };
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(ATSHIFT_GEARBOX_DIR)) {
    if (entry.path().extension() != ".yaml") continue;
    std::ifstream in(entry.path());
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (text.find("format: atshift-gearbox/1") != std::string::npos) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  for (const auto& file : files) addBox(file.stem().string(), 0, loadGearbox(file.string()), true);
  for (int n : kChainSizes) addBox("chain" + std::to_string(n), n, makePlanetaryChain(n), false);
  return cases;
}

/// rhs = [kappa_r·T; 0], the loop of ReducedGearbox::solve.
void assembleRhs(const Eigen::SparseMatrix<double>& kappa_r, const Eigen::Ref<const Eigen::VectorXd>& T,
                 Eigen::VectorXd& rhs) {
  rhs.setZero();
  for (int t = 0; t < kappa_r.outerSize(); ++t) {
    const double value = T[t];
    if (value == 0.0) continue;
    for (Eigen::SparseMatrix<double>::InnerIterator it(kappa_r, t); it; ++it) rhs[it.row()] += it.value() * value;
  }
}

struct DenseParts {
  Eigen::MatrixXd kkt;                 // dense copy of the KKT matrix
  Eigen::LDLT<Eigen::MatrixXd> ldlt;   // of kkt
  Eigen::MatrixXd schur;               // K_r'·I_r⁻¹·K_r
  Eigen::LLT<Eigen::MatrixXd> llt;     // of schur
};

struct KktFixture {
  explicit KktFixture(const LockedSetCase& c)
      : spec(&c),
        ldl_reduced(*c.gearbox, *c.assembly, c.locked, KktSolveMethod::SparseLdl),
        map_reduced(*c.gearbox, *c.assembly, c.locked, KktSolveMethod::DenseMap),
        auto_reduced(*c.gearbox, *c.assembly, c.locked, KktSolveMethod::Automatic) {
    r = ldl_reduced.numReduced();
    m = ldl_reduced.numGearsets();
    size = r + m;
    ldl_data = ldl_reduced.createData();
    map_data = map_reduced.createData();
    auto_data = auto_reduced.createData();
    group.assign(size, 1);
    std::fill(group.begin(), group.begin() + r, 0);
    ldl.analyze(ldl_reduced.kktMatrix(), group);
    ldl.factorize(ldl_reduced.kktMatrix());
    K_r = ldl_reduced.kktMatrix().block(0, r, r, m);
    K_r.makeCompressed();
    inverse_inertia = ldl_reduced.reducedInertia().cwiseInverse();

    const int nT = ldl_reduced.numTorques();
    std::mt19937 generator(1234);
    std::uniform_real_distribution<double> uniform(-500.0, 500.0);
    const auto draw = [&](Eigen::Ref<Eigen::VectorXd> T) {
      T.setZero();
      T[GearboxAssembly::turbineTorqueIndex()] = 600.0 + uniform(generator);
      T[c.assembly->finalDriveTorqueIndex()] = 2000.0 + 2.0 * uniform(generator);
      for (int e : c.slipping) T[GearboxAssembly::elementTorqueIndex(e)] = -600.0 + uniform(generator);
      for (int e : c.locked) T[GearboxAssembly::elementTorqueIndex(e)] = 1e6;  // ignored
    };
    inputs.resize(nT, kPool);
    for (int k = 0; k < kPool; ++k) draw(inputs.col(k));
    full_inputs = inputs;  // worst case for zero-skipping kernels: every free torque nonzero
    for (int k = 0; k < kPool; ++k)
      for (int t : map_reduced.freeTorques())
        if (full_inputs(t, k) == 0.0) full_inputs(t, k) = uniform(generator);
    batch_inputs.resize(nT, kBatch * kBatchPool);
    for (int k = 0; k < kBatch * kBatchPool; ++k) draw(batch_inputs.col(k));
    rhs = Eigen::VectorXd::Zero(size);
    x = Eigen::VectorXd::Zero(size);
    work = Eigen::VectorXd::Zero(size);
    y = Eigen::VectorXd::Zero(r);
    g = Eigen::VectorXd::Zero(m);
    bodies = Eigen::VectorXd::Zero(ldl_reduced.numBodies());
    B = Eigen::MatrixXd::Zero(size, kBatch);
    X = Eigen::MatrixXd::Zero(size, kBatch);
    Y = Eigen::MatrixXd::Zero(r, kBatch);
    G = Eigen::MatrixXd::Zero(m, kBatch);
    T_free = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(map_reduced.freeTorques().size()), kBatch);
    map = Eigen::MatrixXd::Zero(size, static_cast<Eigen::Index>(map_reduced.freeTorques().size()));
  }

  DenseParts& dense() {
    if (!dense_) {
      dense_.emplace();
      dense_->kkt = Eigen::MatrixXd(ldl_reduced.kktMatrix());
      dense_->ldlt.compute(dense_->kkt);
      dense_->schur = Eigen::MatrixXd(Eigen::SparseMatrix<double>(
          K_r.transpose() * inverse_inertia.asDiagonal() * K_r));
      dense_->llt.compute(dense_->schur);
    }
    return *dense_;
  }

  Eigen::Ref<const Eigen::VectorXd> input(int k) const { return inputs.col(k % kPool); }
  Eigen::Ref<const Eigen::VectorXd> fullInput(int k) const { return full_inputs.col(k % kPool); }
  Eigen::Ref<const Eigen::MatrixXd> batch(int k) const {
    return batch_inputs.middleCols((k % kBatchPool) * kBatch, kBatch);
  }
  const Eigen::SparseMatrix<double>& kappa_r() const { return ldl_reduced.reducedKappa(); }

  void schurSolve(const Eigen::VectorXd& b, Eigen::VectorXd& out) {
    // S·F = K_r'·I_r⁻¹·b,  a = I_r⁻¹·(b − K_r·F)
    DenseParts& d = *dense_;
    y = inverse_inertia.cwiseProduct(b.head(r));
    g.noalias() = K_r.transpose() * y;
    d.llt.solveInPlace(g);
    out.tail(m) = g;
    y = b.head(r);
    y.noalias() -= K_r * g;
    out.head(r) = inverse_inertia.cwiseProduct(y);
  }

  const LockedSetCase* spec;
  int r = 0, m = 0, size = 0;
  ReducedGearbox ldl_reduced, map_reduced, auto_reduced;
  ReducedGearboxData ldl_data, map_data, auto_data;
  std::vector<int> group;
  SparseLdl ldl;
  Eigen::SparseMatrix<double> K_r;
  Eigen::VectorXd inverse_inertia;
  Eigen::MatrixXd inputs, full_inputs, batch_inputs;
  Eigen::VectorXd rhs, x, work, y, g, bodies;
  Eigen::MatrixXd B, X, Y, G, T_free, map;
  std::optional<DenseParts> dense_;
};

std::vector<LockedSetCase> g_cases;
std::unique_ptr<KktFixture> g_fixture;
int g_fixture_index = -1;

KktFixture& fixtureFor(int index) {
  if (g_fixture_index != index) {
    g_fixture.reset();  // free the previous set's dense matrices first
    g_fixture = std::make_unique<KktFixture>(g_cases[index]);
    g_fixture_index = index;
  }
  return *g_fixture;
}

void setCounters(benchmark::State& state, KktFixture& f, int rhs_per_iter, long allocations) {
  state.counters["kkt_size"] = f.size;
  state.counters["n_sets"] = f.spec->n_sets;
  state.counters["free_torques"] = static_cast<double>(f.map_reduced.freeTorques().size());
  state.counters["factor_nnz"] = f.ldl.factorNonzeros();
  state.counters["rhs_per_iter"] = rhs_per_iter;
  state.counters["auto_is_dense_map"] = f.auto_reduced.solveMethod() == KktSolveMethod::DenseMap ? 1 : 0;
  state.counters["heap_allocs_per_iter"] =
      state.iterations() > 0 ? static_cast<double>(allocations) / static_cast<double>(state.iterations()) : 0.0;
  state.SetItemsProcessed(state.iterations() * rhs_per_iter);
}

// A reduced-gearbox solve promises no allocation: fail the benchmark if the timed loop allocated.
void requireNoAllocation(benchmark::State& state, long allocations) {
  if (allocations != 0) state.SkipWithError("the timed solve allocated on the heap");
}

using Method = void (*)(benchmark::State&, KktFixture&);

// ---- set-up costs ----
void symbolic(benchmark::State& state, KktFixture& f) {
  const long before = testing::heapAllocations();
  for (auto _ : state) {
    SparseLdl fresh;
    fresh.analyze(f.ldl_reduced.kktMatrix(), f.group);
    benchmark::DoNotOptimize(fresh.factorNonzeros());
  }
  setCounters(state, f, 1, testing::heapAllocations() - before);
}
void numeric(benchmark::State& state, KktFixture& f) {
  const long before = testing::heapAllocations();
  for (auto _ : state) {
    f.ldl.factorize(f.ldl_reduced.kktMatrix());
    benchmark::DoNotOptimize(f.ldl.pivots().data());
    benchmark::ClobberMemory();
  }
  setCounters(state, f, 1, testing::heapAllocations() - before);
}
void denseLdltFactor(benchmark::State& state, KktFixture& f) {
  DenseParts& d = f.dense();
  Eigen::LDLT<Eigen::MatrixXd> ldlt(f.size);
  const long before = testing::heapAllocations();
  for (auto _ : state) {
    ldlt.compute(d.kkt);
    benchmark::DoNotOptimize(ldlt.matrixLDLT().data());
    benchmark::ClobberMemory();
  }
  setCounters(state, f, 1, testing::heapAllocations() - before);
}
void schurLltFactor(benchmark::State& state, KktFixture& f) {
  f.dense();
  Eigen::MatrixXd S(f.m, f.m);
  Eigen::LLT<Eigen::MatrixXd> llt(f.m);
  const long before = testing::heapAllocations();
  for (auto _ : state) {
    S = Eigen::MatrixXd(Eigen::SparseMatrix<double>(f.K_r.transpose() * f.inverse_inertia.asDiagonal() * f.K_r));
    llt.compute(S);
    benchmark::DoNotOptimize(llt.matrixLLT().data());
    benchmark::ClobberMemory();
  }
  setCounters(state, f, 1, testing::heapAllocations() - before);
}
void mapBuild(benchmark::State& state, KktFixture& f) {
  const std::vector<int>& free = f.map_reduced.freeTorques();
  const long before = testing::heapAllocations();
  for (auto _ : state) {
    for (std::size_t k = 0; k < free.size(); ++k) {
      auto column = f.map.col(static_cast<Eigen::Index>(k));
      column.setZero();
      for (Eigen::SparseMatrix<double>::InnerIterator it(f.kappa_r(), free[k]); it; ++it) column[it.row()] = it.value();
      f.ldl.solve(column.data(), column.data(), f.work.data());
    }
    benchmark::DoNotOptimize(f.map.data());
    benchmark::ClobberMemory();
  }
  setCounters(state, f, 1, testing::heapAllocations() - before);
}

// ---- one right-hand side per solve ----
// ReducedGearbox::solve with realistic inputs (full = false) or every free torque nonzero.
void timeReducedSolve(benchmark::State& state, KktFixture& f, const ReducedGearbox& reduced, ReducedGearboxData& data, bool full) {
  int k = 0;
  const long before = testing::heapAllocations();
  for (auto _ : state) {
    reduced.solve(full ? f.fullInput(k++) : f.input(k++), data);
    benchmark::DoNotOptimize(data.solution.data());
    benchmark::ClobberMemory();
  }
  const long allocations = testing::heapAllocations() - before;
  setCounters(state, f, 1, allocations);
  requireNoAllocation(state, allocations);
}
void ldlSolve(benchmark::State& state, KktFixture& f) { timeReducedSolve(state, f, f.ldl_reduced, f.ldl_data, false); }
void ldlSolveFull(benchmark::State& state, KktFixture& f) { timeReducedSolve(state, f, f.ldl_reduced, f.ldl_data, true); }
void mapSolve(benchmark::State& state, KktFixture& f) { timeReducedSolve(state, f, f.map_reduced, f.map_data, false); }
void mapSolveFull(benchmark::State& state, KktFixture& f) { timeReducedSolve(state, f, f.map_reduced, f.map_data, true); }
void autoSolve(benchmark::State& state, KktFixture& f) { timeReducedSolve(state, f, f.auto_reduced, f.auto_data, false); }
void autoSolveFull(benchmark::State& state, KktFixture& f) { timeReducedSolve(state, f, f.auto_reduced, f.auto_data, true); }
void ldlRefactorSolve(benchmark::State& state, KktFixture& f) {
  int k = 0;
  const long before = testing::heapAllocations();
  for (auto _ : state) {
    f.ldl_reduced.refactorize();
    f.ldl_reduced.solve(f.input(k++), f.ldl_data);
    benchmark::DoNotOptimize(f.ldl_data.solution.data());
    benchmark::ClobberMemory();
  }
  setCounters(state, f, 1, testing::heapAllocations() - before);
}
void denseLdltSolve(benchmark::State& state, KktFixture& f) {
  DenseParts& d = f.dense();
  int k = 0;
  const long before = testing::heapAllocations();
  for (auto _ : state) {
    assembleRhs(f.kappa_r(), f.input(k++), f.rhs);
    f.x = d.ldlt.solve(f.rhs);
    f.ldl_reduced.expandSpeeds(f.x.head(f.r), f.bodies);
    benchmark::DoNotOptimize(f.x.data());
    benchmark::ClobberMemory();
  }
  setCounters(state, f, 1, testing::heapAllocations() - before);
}
void schurLltSolve(benchmark::State& state, KktFixture& f) {
  f.dense();
  int k = 0;
  const long before = testing::heapAllocations();
  for (auto _ : state) {
    assembleRhs(f.kappa_r(), f.input(k++), f.rhs);
    f.schurSolve(f.rhs, f.x);
    f.ldl_reduced.expandSpeeds(f.x.head(f.r), f.bodies);
    benchmark::DoNotOptimize(f.x.data());
    benchmark::ClobberMemory();
  }
  setCounters(state, f, 1, testing::heapAllocations() - before);
}
// ---- 100 right-hand sides at once ----
void batchRhs(KktFixture& f, int k) {
  f.B.topRows(f.r).noalias() = f.kappa_r() * f.batch(k);
}
void batchLdl(benchmark::State& state, KktFixture& f) {
  int k = 0;
  const long before = testing::heapAllocations();
  for (auto _ : state) {
    batchRhs(f, k++);
    for (int j = 0; j < kBatch; ++j) f.ldl.solve(f.B.col(j).data(), f.X.col(j).data(), f.work.data());
    benchmark::DoNotOptimize(f.X.data());
    benchmark::ClobberMemory();
  }
  setCounters(state, f, kBatch, testing::heapAllocations() - before);
}
void batchDenseLdlt(benchmark::State& state, KktFixture& f) {
  DenseParts& d = f.dense();
  int k = 0;
  const long before = testing::heapAllocations();
  for (auto _ : state) {
    batchRhs(f, k++);
    f.X = d.ldlt.solve(f.B);
    benchmark::DoNotOptimize(f.X.data());
    benchmark::ClobberMemory();
  }
  setCounters(state, f, kBatch, testing::heapAllocations() - before);
}
void batchSchurLlt(benchmark::State& state, KktFixture& f) {
  DenseParts& d = f.dense();
  int k = 0;
  const long before = testing::heapAllocations();
  for (auto _ : state) {
    batchRhs(f, k++);
    f.Y = f.inverse_inertia.asDiagonal() * f.B.topRows(f.r);
    f.G.noalias() = f.K_r.transpose() * f.Y;
    d.llt.solveInPlace(f.G);
    f.Y = f.B.topRows(f.r);
    f.Y.noalias() -= f.K_r * f.G;
    f.X.topRows(f.r) = f.inverse_inertia.asDiagonal() * f.Y;
    f.X.bottomRows(f.m) = f.G;
    benchmark::DoNotOptimize(f.X.data());
    benchmark::ClobberMemory();
  }
  setCounters(state, f, kBatch, testing::heapAllocations() - before);
}
void batchMap(benchmark::State& state, KktFixture& f) {
  const std::vector<int>& free = f.map_reduced.freeTorques();
  const Eigen::MatrixXd& M = f.map_reduced.denseMap();
  int k = 0;
  const long before = testing::heapAllocations();
  for (auto _ : state) {
    const auto T = f.batch(k++);
    for (int j = 0; j < kBatch; ++j)
      for (std::size_t i = 0; i < free.size(); ++i) f.T_free(static_cast<Eigen::Index>(i), j) = T(free[i], j);
    f.X.noalias() = M * f.T_free;
    benchmark::DoNotOptimize(f.X.data());
    benchmark::ClobberMemory();
  }
  setCounters(state, f, kBatch, testing::heapAllocations() - before);
}

struct NamedMethod {
  const char* name;
  Method method;
};
const NamedMethod kMethods[] = {
    {"symbolic", symbolic},
    {"numeric", numeric},
    {"dense_ldlt_factor", denseLdltFactor},
    {"schur_llt_factor", schurLltFactor},
    {"map_build", mapBuild},
    {"ldl_solve", ldlSolve},
    {"ldl_refactor_solve", ldlRefactorSolve},
    {"dense_ldlt_solve", denseLdltSolve},
    {"schur_llt_solve", schurLltSolve},
    {"map_solve", mapSolve},
    {"auto_solve", autoSolve},
    {"ldl_solve_full", ldlSolveFull},
    {"map_solve_full", mapSolveFull},
    {"auto_solve_full", autoSolveFull},
    {"batch_ldl", batchLdl},
    {"batch_dense_ldlt", batchDenseLdlt},
    {"batch_schur_llt", batchSchurLlt},
    {"batch_map", batchMap},
};

}  // namespace
}  // namespace atshift::bench

int main(int argc, char** argv) {
  using namespace atshift::bench;
  benchmark::Initialize(&argc, argv);
  if (!atshift::testing::allocationCounterWorks()) {
    std::cerr << "allocation counter does not see allocations: the no-allocation checks would be vacuous\n";
    return 1;
  }
  g_cases = allLockedSets();
  for (int index = 0; index < static_cast<int>(g_cases.size()); ++index) {
    const LockedSetCase& c = g_cases[index];
    for (const NamedMethod& named : kMethods) {
      const std::string name = "kkt/" + c.box + "/" + c.label + "/" + named.name;
      const Method method = named.method;
      benchmark::RegisterBenchmark(name.c_str(), [index, method](benchmark::State& state) {
        method(state, fixtureFor(index));
      })->Unit(benchmark::kNanosecond)->MinTime(0.1);
    }
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
