// The powertrain's dynamics (PowertrainDynamics) on the reference powertrain,
// gearboxes/a40g-hauler.yaml: calc (f and y), calcDiff (and the Jacobian d[f; y]/d[x; u])
// and calcHessian (the Hessian of w'[f; y]) in every gear and every upshift's inertia phase,
// in ns per call. These are the NLP callbacks' inner work, once per shooting node and
// integrator stage.
//
// The timed loops must not allocate: the binary counts every malloc and operator new
// (support/allocation_counter.hpp); a benchmark whose loop allocated fails with
// SkipWithError, and every benchmark reports heap_allocs_per_iter.
//
// Inputs: a pool of 64 points (x, u, w) drawn around phi = 0.8 and 1430 rpm, inside every
// table (as tests/powertrain/test_powertrain_dynamics.cpp does), cycled through so that no call can
// reuse the previous result. Fixture: model, data and inputs are built once per locked set,
// outside the timed loops.

#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <iostream>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "atshift/gearbox/gear_table.hpp"
#include "atshift/formats/powertrain_loader.hpp"
#include "atshift/powertrain/powertrain_dynamics.hpp"
#include "support/allocation_counter.hpp"

namespace atshift::bench {
namespace {

constexpr int kPool = 64;

struct DynamicsFixture {
  DynamicsFixture(std::string label_, PowertrainDynamics model_)
      : label(std::move(label_)), model(std::move(model_)), data(model.createData()) {
    std::mt19937 generator(99);
    std::uniform_real_distribution<double> jitter(-1.0, 1.0);
    xs.resize(model.nx(), kPool);
    us.resize(model.nu(), kPool);
    ws.resize(model.nx() + model.ny(), kPool);
    for (int k = 0; k < kPool; ++k) {
      xs(0, k) = 150.0 + 5.0 * jitter(generator);  // w_e [rad/s]
      for (int q = 0; q < model.state().d; ++q)
        xs(1 + q, k) = (q == 0 ? 120.0 : 40.0 + 15.0 * q) + 3.0 * jitter(generator);
      xs(model.state().torsion(), k) = 0.02 + 0.005 * jitter(generator);
      xs(model.state().wheelSpeed(), k) = 2.0 + 0.2 * jitter(generator);
      us(0, k) = 60.0 + 10.0 * jitter(generator);
      for (int s = 0; s < model.state().s; ++s) us(1 + s, k) = -400.0 + 300.0 * jitter(generator);
      for (int i = 0; i < ws.rows(); ++i) ws(i, k) = jitter(generator);
    }
  }
  std::string label;
  PowertrainDynamics model;
  PowertrainDynamicsData data;
  Eigen::MatrixXd xs, us, ws;
};

std::unique_ptr<Powertrain> g_powertrain;
std::vector<std::unique_ptr<DynamicsFixture>> g_fixtures;

void finish(benchmark::State& state, const DynamicsFixture& f, long allocations, long news) {
  const double iterations = static_cast<double>(std::max<benchmark::IterationCount>(state.iterations(), 1));
  state.counters["nx"] = f.model.nx();
  state.counters["nu"] = f.model.nu();
  state.counters["ny"] = f.model.ny();
  state.counters["heap_allocs_per_iter"] = static_cast<double>(allocations) / iterations;
  state.counters["operator_new_per_iter"] = static_cast<double>(news) / iterations;
  if (allocations != 0 || news != 0) state.SkipWithError("the timed evaluation allocated on the heap");
}

enum class Kind { Calc, CalcDiff, CalcHessian };

void run(benchmark::State& state, DynamicsFixture& f, Kind kind) {
  int k = 0;
  const long allocations_before = testing::heapAllocations();
  const long news_before = testing::operatorNewCalls();
  for (auto _ : state) {
    const int j = k++ % kPool;
    switch (kind) {
      case Kind::Calc: f.model.calc(f.data, f.xs.col(j), f.us.col(j)); break;
      case Kind::CalcDiff: f.model.calcDiff(f.data, f.xs.col(j), f.us.col(j)); break;
      case Kind::CalcHessian: f.model.calcHessian(f.data, f.xs.col(j), f.us.col(j), f.ws.col(j)); break;
    }
    benchmark::DoNotOptimize(f.data.values.data());
    benchmark::DoNotOptimize(f.data.jacobian.data());
    benchmark::DoNotOptimize(f.data.hessian.data());
    benchmark::ClobberMemory();
  }
  finish(state, f, testing::heapAllocations() - allocations_before, testing::operatorNewCalls() - news_before);
}

}  // namespace
}  // namespace atshift::bench

int main(int argc, char** argv) {
  using namespace atshift;
  using namespace atshift::bench;
  benchmark::Initialize(&argc, argv);
  if (!testing::allocationCounterWorks()) {
    std::cerr << "allocation counter does not see allocations: the no-allocation checks would be vacuous\n";
    return 1;
  }
  g_powertrain = std::make_unique<Powertrain>(loadPowertrain(std::string(ATSHIFT_GEARBOX_DIR) + "/a40g-hauler.yaml"));
  const Powertrain& pt = *g_powertrain;
  const GearTable table = pt.gearTable();
  for (int g = 0; g < pt.gearbox().numGears(); ++g)
    g_fixtures.push_back(std::make_unique<DynamicsFixture>("gear" + pt.gearbox().gears[g].name,
                                                           PowertrainDynamics::inGear(pt, g)));
  for (const Shift& shift : table.upshifts)
    g_fixtures.push_back(std::make_unique<DynamicsFixture>(
        "shift" + pt.gearbox().gears[shift.from].name + "-" + pt.gearbox().gears[shift.to].name,
        PowertrainDynamics::inShift(pt, shift)));
  const std::pair<const char*, Kind> kinds[] = {
      {"calc", Kind::Calc}, {"calcDiff", Kind::CalcDiff}, {"calcHessian", Kind::CalcHessian}};
  for (const auto& fixture : g_fixtures)
    for (const auto& [name, kind] : kinds) {
      DynamicsFixture* f = fixture.get();
      const Kind k = kind;
      benchmark::RegisterBenchmark(("dynamics/a40g-hauler/" + f->label + "/" + name).c_str(),
                                   [f, k](benchmark::State& state) { run(state, *f, k); })
          ->Unit(benchmark::kNanosecond)
          ->MinTime(0.2);
    }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
