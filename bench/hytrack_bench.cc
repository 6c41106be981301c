// hytrack-bench: Google Benchmark suite. Speeds are compared as ratios against baselines measured
// in the same run (BM_FreeFlightSegment for the solver's fixed cost, bench/scipy_baseline.py for
// an event-loop SciPy implementation); no threshold is asserted anywhere.

#include <sys/resource.h>
#include <unistd.h>

#include <filesystem>
#include <optional>

#include <memory>
#include <string>

#include <benchmark/benchmark.h>

#include "hytrack/controllers/computed_torque_pd.h"
#include "hytrack/models/linear_mechanical_model.h"
#include "hytrack/models/periodic_impacting_reference.h"
#include "hytrack/models/planar_arm.h"
#include "hytrack/solver/extended_reference_builder.h"
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.hpp>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include "hytrack/controllers/controller_registry.h"
#include "hytrack/controllers/tracking_evaluator.h"
#include "hytrack/scenario/comparison.h"
#include "hytrack/models/paper_example.h"
#include "hytrack/models/standard_force.h"
#include "hytrack/scenario/scenario.h"
#include "hytrack/scenario/scenario_document.h"
#include "hytrack/scenario/sweep.h"
#include "hytrack/scenario/sweep_definition.h"
#include "hytrack/scenario/sweep_journal.h"
#include "hytrack/solver/simulator.h"
#include "hytrack/solver/sundials_handles.h"
#include "test_doubles.h"

namespace hytrack {
namespace {

using testing::ZeroLaw;

SimulatorOptions PaperOptions(double tol, IntegrationMethod method = IntegrationMethod::kAdams) {
  SimulatorOptions o;
  o.method = method;
  o.rtol = tol;
  o.atol = tol;
  o.output_dt = 0.0;  // no grid: only the rows around jumps
  return o;
}

// One full closed-loop run of the paper scenario: 30 s, rtol = atol = 1e-10, integrated
// reference, with the default integrator (CVODE Adams) or the exact affine flow.
void RunPaperScenario(benchmark::State& state, const std::string& law, IntegrationMethod method,
                      double sample_period = 0.0) {
  Scenario scenario = Scenario::Paper();
  ControllerSpec spec = scenario.SpecFor(law);
  spec.implementation.sample_period = sample_period;
  const HybridProblem problem = scenario.MakeProblem(spec);
  const Simulator sim(PaperOptions(1e-10, method));
  long impacts = 0;
  for (auto _ : state) {
    SimulationResult r = sim.Simulate(problem);
    impacts = static_cast<long>(r.arc.PlantImpactTimes().size() + r.arc.ReferenceImpactTimes().size());
    benchmark::DoNotOptimize(r);
  }
  state.counters["impacts"] = static_cast<double>(impacts);
  state.counters["runs/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
void BM_PaperScenario(benchmark::State& state, const std::string& law) {
  RunPaperScenario(state, law, IntegrationMethod::kAdams);
}
BENCHMARK_CAPTURE(BM_PaperScenario, pd, std::string("pd"))->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_PaperScenario, ideal, std::string("ideal"))->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_PaperScenario, dissipative, std::string("dissipative"))->Unit(benchmark::kMicrosecond);

// Reference spreading on the paper scenario, against law (12) in the same run: with
// the extended references built by every run (shared:0, a single `compare` run: one more
// integration of the reference over the horizon and a window more) or built once and shared (shared:1, as a
// sweep over x0 does).
void BM_ReferenceSpreading(benchmark::State& state) {
  Scenario scenario = Scenario::Paper();
  HybridProblem problem = scenario.MakeProblem(scenario.SpecFor("reference-spreading"));
  const Simulator sim(PaperOptions(1e-10));
  if (state.range(0) == 1) {
    problem.extended_reference =
        BuildExtendedReference(problem, sim.options(), *problem.law->ExtendedReferenceRequest());
  }
  for (auto _ : state) benchmark::DoNotOptimize(sim.Simulate(problem));
  state.counters["runs/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ReferenceSpreading)->ArgName("shared")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_PaperScenarioAffine(benchmark::State& state, const std::string& law) {
  RunPaperScenario(state, law, IntegrationMethod::kAffine);
}
BENCHMARK_CAPTURE(BM_PaperScenarioAffine, pd, std::string("pd"))->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_PaperScenarioAffine, ideal, std::string("ideal"))->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_PaperScenarioAffine, dissipative, std::string("dissipative"))->Unit(benchmark::kMicrosecond);

// A run with a sliding motion: the mirror law from (2.67, −3.46) slides 0.09 s on its surface.
// Under method affine the sliding segments are carried by the sliding field's Taylor series
// (CVODE's start-up steps at every sliding restart before); Adams is the
// baseline in the same run. The steps counter is the run's.
void BM_SlidingRun(benchmark::State& state, IntegrationMethod method) {
  Scenario scenario = Scenario::Paper();
  testing::SetX0(&scenario, State(2.6666666666666665, -3.4615384615384617));
  const HybridProblem problem = scenario.MakeProblem(scenario.SpecFor("ideal"));
  const Simulator sim(PaperOptions(1e-10, method));
  long steps = 0;
  for (auto _ : state) {
    SimulationResult r = sim.Simulate(problem);
    steps = r.stats.steps;
    benchmark::DoNotOptimize(r);
  }
  state.counters["steps"] = static_cast<double>(steps);
}
BENCHMARK_CAPTURE(BM_SlidingRun, adams, IntegrationMethod::kAdams)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_SlidingRun, affine, IntegrationMethod::kAffine)->Unit(benchmark::kMicrosecond);

// The paper run with law (12) sampled at h = 0.01 s (3 000 samples in 30 s, zero-order hold):
// the cost per sample of the sampled-data implementation (goal: ≤ 5 ms with affine).
void BM_PaperScenarioSampled(benchmark::State& state, IntegrationMethod method) {
  RunPaperScenario(state, "dissipative", method, 0.01);
  state.counters["samples"] = 3000;
}
BENCHMARK_CAPTURE(BM_PaperScenarioSampled, adams, IntegrationMethod::kAdams)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_PaperScenarioSampled, affine, IntegrationMethod::kAffine)->Unit(benchmark::kMicrosecond);

// The horizon scaling of the dissipative run (cost should be linear in the horizon).
void BM_PaperScenarioHorizon(benchmark::State& state) {
  Scenario scenario = Scenario::Paper();
  scenario.t_end = static_cast<double>(state.range(0));
  scenario.reference_source = ReferenceSource::kClosedForm;  // the integrated one drifts (README)
  const HybridProblem problem = scenario.MakeProblem(scenario.SpecFor("dissipative"));
  const Simulator sim(PaperOptions(1e-10));
  for (auto _ : state) benchmark::DoNotOptimize(sim.Simulate(problem));
  state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_PaperScenarioHorizon)->Arg(30)->Arg(60)->Arg(120)->Arg(240)->Arg(1000)->Arg(10000)->Complexity(benchmark::oN)->Unit(benchmark::kMicrosecond);

// The same with the exact affine flow, whose integrated reference does not drift (README), and
// up to 960 s: cost linear in the horizon, i.e. in the number of impacts.
void BM_PaperScenarioHorizonAffine(benchmark::State& state) {
  Scenario scenario = Scenario::Paper();
  scenario.t_end = static_cast<double>(state.range(0));
  const HybridProblem problem = scenario.MakeProblem(scenario.SpecFor("dissipative"));
  const Simulator sim(PaperOptions(1e-10, IntegrationMethod::kAffine));
  long impacts = 0;
  for (auto _ : state) {
    const SimulationResult r = sim.Simulate(problem);
    impacts = static_cast<long>(r.arc.PlantImpactTimes().size() + r.arc.ReferenceImpactTimes().size());
  }
  state.counters["impacts"] = static_cast<double>(impacts);
  state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_PaperScenarioHorizonAffine)->Arg(30)->Arg(60)->Arg(120)->Arg(240)->Arg(480)->Arg(960)->Arg(10000)->Complexity(benchmark::oN)->Unit(benchmark::kMicrosecond);

// A free ball (ε = 0.9, f = −10) dropped from `height` and run for 3 s: the plant alone.
HybridProblem FreeBall(double height) {
  return testing::OneDofProblem(testing::GravityPlant(0.9), std::make_shared<ZeroLaw>(), State(height, 0.0), 3.0);
}

// Dropped from 1 m: impacts at 0.447 s and then every 2·0.9^k·4.47/10 s, 4 of them in 3 s.
void BM_FreeBallPerImpact(benchmark::State& state) {
  const HybridProblem p = FreeBall(1.0);
  const Simulator sim(PaperOptions(1e-10));
  long impacts = 0;
  for (auto _ : state) {
    SimulationResult r = sim.Simulate(p);
    impacts += static_cast<long>(r.arc.PlantImpactTimes().size());
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(impacts);  // items/s = impacts per second
}
BENCHMARK(BM_FreeBallPerImpact)->Unit(benchmark::kMicrosecond);

// Baseline measured in the same run: one impact-free segment of the same ball (set-up + one
// CVODE segment). Ratios against it show what events cost beyond the solver's fixed cost.
void BM_FreeFlightSegment(benchmark::State& state) {
  const HybridProblem p = FreeBall(100.0);  // falls 45 m in 3 s: no impact
  const Simulator sim(PaperOptions(1e-10));
  for (auto _ : state) benchmark::DoNotOptimize(sim.Simulate(p));
}
BENCHMARK(BM_FreeFlightSegment)->Unit(benchmark::kMicrosecond);

// Baseline measured in the same run: the cost of one CVODE Adams step by itself, on a 4-state
// linear ODE (two damped oscillators) over 30 s at rtol = atol = 1e-10, no events, no roots, one
// CVodeReInit per run, raw SUNDIALS API. Counter ns_per_step: CVODE's floor per step on a system
// of this size, which the event-driven runs above cannot go below.
void BM_CvodeStepFloor(benchmark::State& state) {
  sundials::Context context;
  const NVectorPtr y(N_VNew_Serial(4, context));
  double* q = N_VGetArrayPointer(y.get());
  auto rhs = [](sunrealtype, N_Vector yv, N_Vector dv, void*) {
    const double* a = N_VGetArrayPointer(yv);
    double* d = N_VGetArrayPointer(dv);
    d[0] = a[1];
    d[1] = -a[0] - 0.1 * a[1];
    d[2] = a[3];
    d[3] = -0.2 * a[2] - 0.4 * a[3];
    return 0;
  };
  auto start = [q] { q[0] = 1.0; q[1] = 0.0; q[2] = 2.0; q[3] = 10.0; };
  start();
  const CvodeMemory cvode(CVodeCreate(CV_ADAMS, context));
  void* mem = cvode.get();
  CheckCvode(CVodeInit(mem, rhs, 0.0, y.get()), "CVodeInit");
  CheckCvode(CVodeSStolerances(mem, 1e-10, 1e-10), "CVodeSStolerances");
  const SunNonlinearSolverPtr nls(SUNNonlinSol_FixedPoint(y.get(), 0, context));
  CheckCvode(CVodeSetNonlinearSolver(mem, nls.get()), "CVodeSetNonlinearSolver");
  long steps = 0;
  for (auto _ : state) {
    start();
    CheckCvode(CVodeReInit(mem, 0.0, y.get()), "CVodeReInit");
    double t = 0.0;
    while (t < 30.0) CheckCvode(CVode(mem, 30.0, y.get(), &t, CV_ONE_STEP), "CVode");
    long n = 0;
    CVodeGetNumSteps(mem, &n);
    steps += n;
  }
  state.counters["steps/run"] = static_cast<double>(steps) / static_cast<double>(state.iterations());
  // Displayed as time per step.
  state.counters["per_step"] = benchmark::Counter(
      static_cast<double>(steps), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_CvodeStepFloor)->Unit(benchmark::kMicrosecond);

// Sweep throughput: the dissipative law from a 4 × 4 grid of initial states, one thread.
void BM_SweepThroughput(benchmark::State& state) {
  Scenario scenario = Scenario::Paper();
  const Simulator sim(PaperOptions(1e-10));
  long runs = 0;
  for (auto _ : state) {
    for (int i = 0; i < 4; ++i) {
      for (int k = 0; k < 4; ++k) {
        testing::SetX0(&scenario, State(0.5 * i, 2.0 + 2.0 * k));
        benchmark::DoNotOptimize(sim.Simulate(scenario.MakeProblem(scenario.SpecFor("dissipative"))));
        ++runs;
      }
    }
  }
  state.SetItemsProcessed(runs);  // items/s = runs per second
}
BENCHMARK(BM_SweepThroughput)->Unit(benchmark::kMillisecond);

// `hytrack sweep` throughput, the goal (>= 2000 runs/s on 2 cores): RunSweep over a
// 10 × 10 grid of initial states of the paper scenario (30 s, dissipative law), summaries only,
// with 1 and 2 threads and either integrator. items/s = runs per second (wall clock).
void BM_RunSweep(benchmark::State& state) {
  const ScenarioDocument doc =
      ScenarioDocument::FromText(state.range(1) != 0 ? "solver:\n  method: affine\n" : "", "paper");
  SweepOptions o;
  o.axes = {SweepAxis::Parse("x1_0=0.5:5:10"), SweepAxis::Parse("x2_0=1:10:10")};
  o.controllers = {"dissipative"};
  o.threads = static_cast<int>(state.range(0));
  long runs = 0;
  for (auto _ : state) {
    RunSweep(doc, o, [&](const SweepRow& row) { benchmark::DoNotOptimize(row.d_eps_final); ++runs; });
  }
  state.SetItemsProcessed(runs);
}
// Second argument: 0 for CVODE Adams (the default), 1 for the exact affine flow.
BENCHMARK(BM_RunSweep)->ArgNames({"threads", "affine"})->Args({1, 0})->Args({2, 0})->Args({1, 1})->Args({2, 1})->Unit(benchmark::kMillisecond)->UseRealTime();

// The journal's cost (at most 5 % of sweep throughput): the affine sweep of all three
// laws over 16 × 16 initial states (the fastest rows, so the largest relative cost), 2 threads,
// every row formatted as sweep.csv's line; journal = 0 keeps the lines in memory (the baseline),
// 1 appends each point's lines to a SweepJournal as `hytrack sweep` does (one write(2) per
// point, fdatasync once a second). items/s = runs per second.
void BM_SweepJournal(benchmark::State& state) {
  const ScenarioDocument doc = ScenarioDocument::FromText("solver:\n  method: affine\n", "paper");
  SweepOptions o;
  o.axes = {SweepAxis::Parse("x1_0=0:5:16"), SweepAxis::Parse("x2_0=-5:15:16")};
  o.threads = 2;
  SweepDefinition definition;
  definition.axes = o.axes;
  definition.controllers = {"pd", "ideal", "dissipative"};
  definition.version = HytrackVersion();
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("hytrack_bench_journal_" + std::to_string(::getpid()));
  long runs = 0;
  for (auto _ : state) {
    std::filesystem::remove_all(dir);
    std::optional<SweepJournal> journal;
    if (state.range(0) != 0) journal.emplace(SweepJournal::Lead(dir, definition, false));
    std::string kept, point;
    int in_point = 0;
    RunSweep(doc, o, [&](const SweepRow& row) {
      point += SweepCsvLine(row);
      ++runs;
      if (++in_point < 3) return;
      if (journal) {
        journal->Append(row.point, point);
      } else {
        kept += point;
      }
      point.clear();
      in_point = 0;
    });
    if (journal) journal->Remove();
    benchmark::DoNotOptimize(kept);
  }
  state.SetItemsProcessed(runs);
}
BENCHMARK(BM_SweepJournal)->ArgName("journal")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// Memory stays flat as a sweep grows: the peak resident set after a 100-point sweep (warm-up)
// and after a sweep of state.range(0) points, both in this process; the counter is the growth
// [kB] (0 when flat; the kernel reports in kB pages).
void BM_SweepMemory(benchmark::State& state) {
  auto peak_kb = [] {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return static_cast<double>(u.ru_maxrss);
  };
  const ScenarioDocument doc = ScenarioDocument::FromText("t_end: 6\n", "paper");
  SweepOptions warm;
  warm.axes = {SweepAxis::Parse("x1_0=0.5:5:10"), SweepAxis::Parse("x2_0=1:10:10")};
  warm.threads = 2;
  SweepOptions big = warm;
  big.axes[1] = SweepAxis{"x2_0", 1.0, 10.0, static_cast<int>(state.range(0) / 10)};
  double growth = 0.0;
  for (auto _ : state) {
    RunSweep(doc, warm, [](const SweepRow& r) { benchmark::DoNotOptimize(r.d_eps_final); });
    const double before = peak_kb();
    RunSweep(doc, big, [](const SweepRow& r) { benchmark::DoNotOptimize(r.d_eps_final); });
    growth = peak_kb() - before;
  }
  state.counters["peak_rss_growth_kB"] = growth;
  state.counters["points"] = static_cast<double>(state.range(0));
}
BENCHMARK(BM_SweepMemory)->Arg(1000)->Arg(10000)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// The paper's scenario over `t_end` with `law`, as `compare` would run it: the analytic
// reference under CVODE (the integrated one drifts, README), the integrated one under affine
// (exact, and affine refuses the time-dependent closed form); the 0.01 s grid.
TrackingEvaluation RunStreamed(const std::string& law, IntegrationMethod method, double t_end,
                               long* rows = nullptr) {
  Scenario scenario = Scenario::Paper();
  scenario.t_end = t_end;
  scenario.solver.method = method;
  if (method != IntegrationMethod::kAffine) scenario.reference_source = ReferenceSource::kClosedForm;
  const ControllerSpec spec = scenario.SpecFor(law);
  TrackingEvaluationOptions options = EvaluationOptionsFor(scenario, spec);
  options.keep_series = false;
  TrackingEvaluator evaluator(scenario.Yardstick(), options, scenario.t0, scenario.t_end);
  // Streamed as `compare` streams, without the files: nothing is kept but the evaluator's state.
  const SimulationResult r = Simulator(scenario.solver).Simulate(scenario.MakeProblem(spec), &evaluator);
  TrackingEvaluation e = evaluator.Finish(r);
  if (rows != nullptr) *rows = e.rows;
  return e;
}

// A long run: 10^4 s, every law, both integrators, streamed (10^6 grid rows): the run
// time docs/performance.md states. Compare with BM_PaperScenarioHorizon (no grid) for the
// cost of the rows.
void BM_LongHorizon(benchmark::State& state, const std::string& law, IntegrationMethod method) {
  long rows = 0, impacts = 0;
  for (auto _ : state) {
    const TrackingEvaluation e = RunStreamed(law, method, 1e4, &rows);
    impacts = e.reference_impact_count + e.plant_impact_count;
  }
  state.counters["rows"] = static_cast<double>(rows);
  state.counters["impacts"] = static_cast<double>(impacts);
}
BENCHMARK_CAPTURE(BM_LongHorizon, pd_adams, std::string("pd"), IntegrationMethod::kAdams)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_LongHorizon, ideal_adams, std::string("ideal"), IntegrationMethod::kAdams)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_LongHorizon, dissipative_adams, std::string("dissipative"), IntegrationMethod::kAdams)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_LongHorizon, pd_affine, std::string("pd"), IntegrationMethod::kAffine)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_LongHorizon, ideal_affine, std::string("ideal"), IntegrationMethod::kAffine)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_LongHorizon, dissipative_affine, std::string("dissipative"), IntegrationMethod::kAffine)->Unit(benchmark::kMillisecond)->Iterations(1);

// Memory stays flat in the horizon of a streamed run: the peak resident set after a 3.1·10^4 s
// run (warm-up: past the 10 000-entry list cap, at one reference impact per 3 s) and after a
// run of state.range(0) seconds, both in this process; the counter is the growth [kB] (0 when
// flat). The same law and grid as BM_LongHorizon (dissipative, Adams, analytic reference).
void BM_LongRunMemory(benchmark::State& state) {
  auto peak_kb = [] {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return static_cast<double>(u.ru_maxrss);
  };
  double growth = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(RunStreamed("dissipative", IntegrationMethod::kAdams, 3.1e4));
    const double before = peak_kb();
    benchmark::DoNotOptimize(RunStreamed("dissipative", IntegrationMethod::kAdams, static_cast<double>(state.range(0))));
    growth = peak_kb() - before;
  }
  state.counters["peak_rss_growth_kB"] = growth;
  state.counters["horizon_s"] = static_cast<double>(state.range(0));
}
BENCHMARK(BM_LongRunMemory)->Arg(100000)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// The two-link arm of examples/scenarios/arm-floor.yaml tracking its generated reference with the
// computed-torque PD over 4.8 s (9 impacts per copy), Adams at rtol = atol = 1e-10, the
// closed-form reference and no output grid: the run bench/scipy_arm_baseline.py times with
// solve_ivp (DOP853) for the ratio.
void BM_ArmTracking(benchmark::State& state) {
  const auto arm = std::make_shared<PlanarArm>(PlanarArmParameters{});
  PeriodicReferenceOptions o;
  o.q_impact = (Eigen::VectorXd(2) << 0.6, -1.2).finished();
  o.v_pre = (Eigen::VectorXd(2) << -2.0, 0.0).finished();
  o.period = 0.5;
  HybridProblem p;
  p.model = arm;
  const auto reference = std::make_shared<PeriodicImpactingReference>(arm, o);
  p.reference = reference;
  p.reference_source = ReferenceSource::kClosedForm;
  p.law = std::make_shared<ComputedTorquePd>(ComputedTorquePd::Diagonal(2, 100.0, 20.0));
  p.q0 = (Eigen::VectorXd(2) << 0.62, -1.21).finished();
  p.v0 = reference->v_post();
  p.t_end = 4.8;
  SimulatorOptions options;
  options.output_dt = 0.0;
  const Simulator simulator(options);
  long impacts = 0;
  for (auto _ : state) {
    const SimulationResult r = simulator.Simulate(p);
    impacts = static_cast<long>(r.arc.PlantImpactTimes().size());
    benchmark::DoNotOptimize(r.end_time);
  }
  state.counters["plant_impacts"] = static_cast<double>(impacts);
}
BENCHMARK(BM_ArmTracking)->Unit(benchmark::kMicrosecond);

// The two-mass oscillator of examples/scenarios/two-mass.yaml (a linear model, n = 2) under law
// (12) over 4.5 s, Adams and the exact flow, the closed-form reference and no output grid: the
// cost of the loop at n = 2 on the same method as BM_PaperScenario at n = 1.
void BM_TwoMass(benchmark::State& state, IntegrationMethod method) {
  const Scenario scenario = LoadScenarioFile(std::string(HYTRACK_SOURCE_DIR) + "/examples/scenarios/two-mass.yaml");
  const HybridProblem p = scenario.MakeProblem(scenario.SpecFor("dissipative"));
  const Simulator simulator(PaperOptions(1e-10, method));
  long impacts = 0;
  for (auto _ : state) {
    const SimulationResult r = simulator.Simulate(p);
    impacts = static_cast<long>(r.arc.PlantImpactTimes().size());
    benchmark::DoNotOptimize(r.end_time);
  }
  state.counters["plant_impacts"] = static_cast<double>(impacts);
}
BENCHMARK_CAPTURE(BM_TwoMass, adams, IntegrationMethod::kAdams)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_TwoMass, affine, IntegrationMethod::kAffine)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace hytrack


BENCHMARK_MAIN();
