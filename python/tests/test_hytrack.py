"""pytest suite of the Python module: checks against the closed form (15), the theory and the
C++ command line, never against copied output."""
import os

import numpy as np
import pytest

import hytrack

EXAMPLES = os.path.join(os.environ.get("HYTRACK_SOURCE_DIR", "."), "examples", "scenarios")


@pytest.fixture(scope="module")
def paper():
    return hytrack.run()


def test_arc_arrays_have_one_row_per_sample(paper):
    arc = paper["runs"]["dissipative"]["arc"]
    n = arc["t"].shape[0]
    assert n > 3000  # 30 s on a 0.01 s grid plus the jump rows
    for key in ("j_r", "j_x", "mode", "d_eps", "V", "e_euclid", "lambda", "g_N", "contact"):
        assert arc[key].shape == (n,), key
    for key in ("r_q", "r_v", "q", "v", "u"):
        assert arc[key].shape == (n, 1), key
    assert np.all(np.diff(arc["t"]) >= 0)
    assert np.all(np.diff(arc["j_r"]) >= 0) and np.all(np.diff(arc["j_x"]) >= 0)


def test_reference_matches_the_closed_form_15(paper):
    # (15) with G = 10, eps = 1/2, v = 5: period 3, apex at tau = 2.
    arc = paper["runs"]["dissipative"]["arc"]
    t, r1 = arc["t"], arc["r_q"][:, 0]
    tau = np.mod(t, 3.0)
    rising = tau < 2.0
    closed = np.where(rising, 5 * tau - 1.25 * tau**2, 5.0 - 5.0 * (tau - 2.0) ** 2)
    grid = np.abs(tau - np.round(tau)) > 1e-6  # away from impacts (the copies may differ by j)
    assert np.max(np.abs(r1[grid] - closed[grid])) < 1e-6


def test_dissipative_law_converges_and_v_does_not_rise(paper):
    s = paper["runs"]["dissipative"]["summary"]
    assert s["status"] == "reached_end" and s["converged"]
    assert s["d_eps_final"] < 1e-3 * s["d_eps_initial"]
    assert s["lyapunov"]["max_rise"]["flow"] < 1e-9 and s["lyapunov"]["max_rise"]["jump"] < 1e-9
    assert paper["runs"]["dissipative"]["arc"]["d_eps"][-1] == s["d_eps_final"]
    assert len(s["reference_impacts"]) == len(s["plant_impacts"]) == 9
    # Impact-time mismatch shrinks (Figure 3's narrowing peaks).
    m = np.abs(s["impact_mismatch"])
    assert m[-1] < 1e-2 * m[0]


def test_events_carry_jump_counters(paper):
    events = paper["runs"]["dissipative"]["events"]
    impacts = [e for e in events if e["kind"] == "impact"]
    assert impacts and all(e["copy"] in ("reference", "plant", "both") for e in impacts)
    assert impacts[-1]["j_r"] == 9 and impacts[-1]["j_x"] == 9


def test_python_callable_force_equals_the_built_in():
    a = hytrack.run(controllers=["dissipative"], set={"t_end": 10})
    b = hytrack.run(controllers=["dissipative"], set={"t_end": 10}, force=lambda t, x1, x2: -10.0)
    assert a["runs"]["dissipative"]["summary"]["d_eps_final"] == b["runs"]["dissipative"]["summary"]["d_eps_final"]


def test_python_callable_feedforward_and_dict_scenario():
    # Free fall of both copies (u_ff = 0, f = -G): the reference is a ball bouncing with eps = 1/2
    # from r(0) = (5, 0): first impact at sqrt(2*5/10) = 1 s.
    out = hytrack.run(scenario={"reference": {"feedforward": {"type": "zero"}, "r0": [5, 0]}, "t_end": 1.5},
                      controllers=["pd"], feedforward=lambda t, x1, x2: 0.0)
    s = out["runs"]["pd"]["summary"]
    assert s["reference_impacts"][0] == pytest.approx(1.0, abs=1e-9)


def test_scenario_file_and_text():
    a = hytrack.run(file=os.path.join(EXAMPLES, "paper.yaml"), controllers=["dissipative"])
    b = hytrack.run(text="controllers: [dissipative]\n")
    assert a["runs"]["dissipative"]["summary"]["d_eps_final"] == b["runs"]["dissipative"]["summary"]["d_eps_final"]


def test_bad_input_raises_value_error_naming_key_value_rule():
    with pytest.raises(ValueError, match=r"plant.restitution = 1.5. Violated constraint: 0 < restitution <= 1"):
        hytrack.run(set={"plant.restitution": 1.5})
    with pytest.raises(ValueError, match=r"test-key"):
        hytrack.run(text="test-key: 1\n")
    with pytest.raises(ValueError):
        hytrack.run(file="/nonexistent.yaml")


def test_sweep_columns_and_thread_independence():
    kwargs = dict(axes={"x1_0": (1, 3, 3), "x2_0": (4, 10, 2)}, controllers=["pd", "dissipative"])
    one = hytrack.sweep(threads=1, **kwargs)
    two = hytrack.sweep(threads=2, **kwargs)
    assert len(one["controller"]) == 3 * 2 * 2
    assert np.array_equal(one["d_eps_final"], two["d_eps_final"])
    assert list(one["q1_0"][::4]) == [1.0, 2.0, 3.0]
    assert one["theorem_two"][:2] == ["n/a", "1"]  # PD makes no claim; the paper's gains satisfy (13)
    # A sweep point equals the single run.
    single = hytrack.run(set={"x1_0": 3.0, "x2_0": 10.0}, controllers=["dissipative"])
    assert one["d_eps_final"][-1] == single["runs"]["dissipative"]["summary"]["d_eps_final"]


def test_check_theorem_two_matches_the_paper():
    r = hytrack.check_theorem_two([[1.25, 1.25], [1.25, 3.75]], 0.2, 0.4)
    assert r["holds"] and r["lmi_max_eigenvalue"] == pytest.approx(-0.5)
    # Q = -(PA + A^T P) = I/2, so c = lambda_min(P^-1/2 Q P^-1/2) = 0.5 / lambda_max(P).
    P = np.array([[1.25, 1.25], [1.25, 3.75]])
    assert r["decay_rate"] == pytest.approx(0.5 / np.linalg.eigvalsh(P).max(), rel=1e-12)
    assert not hytrack.check_theorem_two([[1, 0], [0, 1]], 0.2, 0.4)["holds"]


def test_affine_method_reference_is_15_to_rounding_and_refuses_callables():
    # The exact flow of the affine segments: the integrated reference meets (15) to rounding,
    # far below CVODE's 1e-6 above, and a Python callable (not declared affine) is refused.
    run = hytrack.run(text="solver:\n  method: affine\n")["runs"]["dissipative"]
    arc = run["arc"]
    t, r1 = arc["t"], arc["r_q"][:, 0]
    tau = np.mod(t, 3.0)
    closed = np.where(tau < 2.0, 5 * tau - 1.25 * tau**2, 5.0 - 5.0 * (tau - 2.0) ** 2)
    grid = np.abs(tau - np.round(tau)) > 1e-6
    assert np.max(np.abs(r1[grid] - closed[grid])) < 1e-12
    assert run["summary"]["reference_impact_drift"] < 1e-13
    with pytest.raises(ValueError, match="method = affine"):
        hytrack.run(text="solver:\n  method: affine\n", force=lambda t, x1, x2: -10.0)


def test_sliding_motion_is_reported_like_the_command_line():
    # Law (12) from x(0) = (1, -1) slides on V_c = V_a (between cases a and c); on the sliding
    # rows s = V_c - V_a stays at zero, which is the definition the simulator continues.
    out = hytrack.run(set={"x1_0": 1.0, "x2_0": -1.0}, controllers=["dissipative"])
    run = out["runs"]["dissipative"]
    sliding = run["summary"]["sliding"]["intervals"]
    assert len(sliding) >= 1 and run["summary"]["sliding"]["count"] == len(sliding)
    first = sliding[0]
    assert first["modes"] == [0, 2]
    assert first["entry"]["rate_positive"] < 0 < first["entry"]["rate_negative"]
    assert 0.0 < first["entry"]["alpha"] < 1.0
    arc = run["arc"]
    on = arc["sliding_mode"] >= 0
    assert np.any(on) and np.all(arc["mode"][on] == 0) and np.all(arc["sliding_mode"][on] == 2)
    eps = 0.5
    P = np.array([[1.25, 1.25], [1.25, 3.75]])
    r = np.column_stack((arc["r_q"][:, 0], arc["r_v"][:, 0]))[on]
    x = np.column_stack((arc["q"][:, 0], arc["v"][:, 0]))[on]
    ea, ec = x - r, x / eps + r
    va = np.einsum("ij,jk,ik->i", ea, P, ea)
    vc = np.einsum("ij,jk,ik->i", ec, P, ec)
    assert np.max(np.abs(vc - va)) < 1e-8 * np.max(va)
    kinds = [e["kind"] for e in run["events"]]
    assert "sliding_start" in kinds and "sliding_end" in kinds
    start = next(e for e in run["events"] if e["kind"] == "sliding_start")
    assert start["sliding"]["modes"] == (0, 2)


def test_sampled_implementation_reports_the_ultimate_bound():
    # A zero-order hold at h = 0.01 s: summary fields as in summary.json, and the same
    # validation as the command line.
    out = hytrack.run(set={"implementation.sample_period": 0.01}, controllers=["dissipative"])
    summary = out["runs"]["dissipative"]["summary"]
    assert summary["d_eps_ultimate"] >= summary["d_eps_final"] > 0
    assert summary["u_requested_max"] > 0 and summary["saturated_fraction"] == 0
    assert "ultimately bounded" in summary["narrative"]
    with pytest.raises(ValueError, match="implementation.delay"):
        hytrack.run(set={"implementation.sample_period": 0.01, "implementation.delay": 0.5})


P = [[1.25, 1.25], [1.25, 3.75]]
EPS, KP, KD = 0.5, 0.2, 0.4


def twelve_in_python(general=False):
    """Law (12) written in Python: the same functions, watched set, rates and target (q, v, a) as
    the built-in law, in the same floating-point order (V and its rates from hytrack's own
    functions), in the paper plant's names or (general=True) in the form for any model."""
    def switching(t, r1, r2, x1, x2):
        va, vb, vc = hytrack.lyapunov_functions(r1, r2, x1, x2, P, EPS)
        return (r2, vb - va, vc - va)

    def mode(signs):
        if signs[0] >= 0:
            return 0 if signs[1] >= 0 else 1
        return 0 if signs[2] >= 0 else 2

    def watches(i, signs):  # r2 always; V_b - V_a while r2 >= 0, V_c - V_a while r2 < 0
        return i == 0 or (i == 1) == (signs[0] >= 0)

    def rates(t, r1, r2, x1, x2, dr1, dr2, dx1, dx2):
        ra, rb, rc = hytrack.lyapunov_rates(r1, r2, x1, x2, dr1, dr2, dx1, dx2, P, EPS)
        return (dr2, rb - ra, rc - ra)

    # The target of each mode: r (a), its pre-image G^-1 r = -r/eps (b), its image -eps r (c).
    scale = {0: 1.0, 1: -1.0 / EPS, 2: -EPS}

    def control(t, r1, r2, x1, x2, f_r, f_x, u_ff, m):
        k = scale[m]
        return (k * (u_ff + f_r) - KP * (x1 - k * r1) - KD * (x2 - k * r2)) - f_x

    def control_general(t, r_q, r_v, r_a, q, v, M, h, m):
        k = scale[m]
        return M @ (k * r_a - KP * (q - k * r_q) - KD * (v - k * r_v)) + h

    def switching_general(t, r_q, r_v, q, v):
        return switching(t, r_q[0], r_v[0], q[0], v[0])

    def rates_general(t, r_q, r_v, r_a, q, v, a):
        return rates(t, r_q[0], r_v[0], q[0], v[0], r_v[0], r_a[0], v[0], a[0])

    if general:
        return {"n_switching": 3, "switching": switching_general, "mode": mode, "control": control_general,
                "watches": watches, "rates": rates_general}
    return {"n_switching": 3, "switching": switching, "mode": mode, "control": control,
            "watches": watches, "rates": rates}


@pytest.mark.parametrize("general", [False, True])
def test_python_law_written_as_12_reproduces_the_built_in_bit_for_bit(general):
    out = hytrack.run(controllers=["dissipative", "py-twelve"], laws={"py-twelve": twelve_in_python(general)})
    a, b = out["runs"]["dissipative"]["arc"], out["runs"]["py-twelve"]["arc"]
    assert np.array_equal(a["t"], b["t"])
    for key in ("q", "v", "u", "mode", "sliding_mode"):
        assert np.array_equal(a[key], b[key]), key
    assert out["runs"]["py-twelve"]["summary"]["d_eps_final"] == out["runs"]["dissipative"]["summary"]["d_eps_final"]


def test_python_law_sweeps_are_thread_independent_and_errors_name_the_law():
    law = {"py-twelve": twelve_in_python()}
    axes = {"x1_0": (1.0, 3.0, 3), "x2_0": (2.0, 10.0, 2)}
    one = hytrack.sweep(axes=axes, controllers=["py-twelve", "dissipative"], threads=1, laws=law)
    two = hytrack.sweep(axes=axes, controllers=["py-twelve", "dissipative"], threads=2, laws=law)
    assert list(one["status"]) == list(two["status"])
    assert np.array_equal(one["d_eps_final"], two["d_eps_final"])
    py_rows = one["controller"] == np.array(["py-twelve"] * len(one["controller"]))
    assert np.array_equal(one["d_eps_final"][py_rows], one["d_eps_final"][~py_rows])

    def broken(t, r1, r2, x1, x2, f_r, f_x, u_ff, m):
        if t > 1.0:
            raise RuntimeError("boom")
        return 0.0
    out = hytrack.run(controllers=["bad"], laws={"bad": {"control": broken}})
    summary = out["runs"]["bad"]["summary"]
    assert summary["status"] == "model_failure" and "law 'bad'" in summary["message"]
    with pytest.raises(ValueError, match="name of its own"):
        hytrack.run(laws={"pd": {"control": broken}})
    with pytest.raises(ValueError, match=r"laws\['empty'\]\['control'\]"):
        hytrack.run(laws={"empty": {}})


def test_python_refuses_a_grid_it_cannot_return():
    with pytest.raises(ValueError, match="rows per run"):
        hytrack.run(set={"t_end": 1e6}, controllers=["pd"])


def test_ctrl_c_stops_a_long_run_with_keyboard_interrupt():
    # 10^6 s without a grid takes about 30 s; a simulated Ctrl-C after 0.5 s ends it at once.
    import _thread
    import threading
    import time

    timer = threading.Timer(0.5, _thread.interrupt_main)
    start = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        hytrack.run(text="t_end: 1.0e6\nsolver:\n  output_dt: 0\nreference:\n  source: analytic\n",
                    controllers=["dissipative"])
    timer.join()
    assert time.monotonic() - start < 5.0


def test_ctrl_c_stops_a_sweep_with_keyboard_interrupt():
    import _thread
    import threading
    import time

    timer = threading.Timer(0.5, _thread.interrupt_main)
    start = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        # 40 x 40 points of 300 s: about a minute on two threads.
        hytrack.sweep(text="t_end: 300\n", axes={"x1_0": (0, 5, 40), "x2_0": (-5, 15, 40)}, threads=2)
    timer.join()
    assert time.monotonic() - start < 10.0


# what a new user tripped over in Python.

def pd_with_params(t, r1, r2, x1, x2, f_r, f_x, u_ff, mode, params):
    return -f_x + u_ff + f_r - params["kp"] * (x1 - r1) - params["kd"] * (x2 - r2)


def pd_without_params(t, r1, r2, x1, x2, f_r, f_x, u_ff, mode):
    return -f_x + u_ff + f_r - 0.2 * (x1 - r1) - 0.4 * (x2 - r2)


def test_a_python_law_sees_the_swept_gains_and_equals_the_built_in_pd():
    axes = {"gains.kp": (0.1, 1.0, 4)}
    mine = hytrack.sweep(axes=axes, set={"gains.P": "synthesize"}, controllers=["mine"],
                         laws={"mine": {"control": pd_with_params}})
    pd = hytrack.sweep(axes=axes, set={"gains.P": "synthesize"}, controllers=["pd"])
    assert len(set(mine["d_eps_final"])) == 4  # the axis changes the result
    # The built-in pd is this law (case a of (12) with the law's own gains), to the solver's tolerance.
    assert np.allclose(mine["d_eps_final"], pd["d_eps_final"], rtol=1e-6, atol=1e-9)


def test_a_swept_gain_no_python_law_reads_is_warned_about():
    with pytest.warns(UserWarning, match=r"never read params\['kp'\].*gains.kp"):
        out = hytrack.sweep(axes={"gains.kp": (0.2, 0.3, 2)}, controllers=["mine"],
                            laws={"mine": {"control": pd_without_params}})
    assert out["d_eps_final"][0] == out["d_eps_final"][1]


def test_a_python_law_sweep_runs_on_one_thread_and_says_so():
    axes = {"x1_0": (1.0, 3.0, 3), "x2_0": (2.0, 10.0, 2)}
    law = {"mine": {"control": pd_with_params}}
    one = hytrack.sweep(axes=axes, controllers=["mine"], laws=law, threads=1)
    with pytest.warns(UserWarning, match="runs on one thread"):
        two = hytrack.sweep(axes=axes, controllers=["mine"], laws=law, threads=2)
    assert np.array_equal(one["d_eps_final"], two["d_eps_final"])


@pytest.mark.parametrize("definition, says", [
    ({"control": pd_without_params, "n_swiching": 1}, r"laws\['mine'\]\['n_swiching'\].*a known key"),
    ({"control": pd_without_params, "n_switching": 1, "switching": lambda t, r1, r2, x1, x2: [x1],
      "mode": lambda signs: 7}, r"law 'mine': mode\(\) returned 7 .*\[0, n_modes = 2\)"),
    ({"control": pd_without_params, "n_switching": 2, "switching": lambda t, r1, r2, x1, x2: [x1]},
     r"law 'mine': switching\(\) returned 1 values"),
    ({"control": lambda *args: "fast"}, r"law 'mine': control\(\) returned 'fast' at t = 0, not a float"),
    ({"control": 3}, r"laws\['mine'\]\['control'\] = 3. Violated constraint: a callable"),
    ({"control": pd_without_params, "n_switching": "2"}, r"laws\['mine'\]\['n_switching'\] = '2'.*an integer"),
])
def test_python_laws_are_checked_as_yaml_laws_are(definition, says):
    with pytest.raises(ValueError, match=says):
        hytrack.run(laws={"mine": definition}, controllers=["mine"], set={"t_end": 1})


def test_a_feedforward_of_t_alone_runs_and_its_errors_name_it():
    built_in = hytrack.run(controllers=["pd"], set={"t_end": 5})["runs"]["pd"]["arc"]
    G, eps, v = 10.0, 0.5, 5.0
    def u_ff(t):  # (14)
        tau = t % (v / (eps * G) * (1 + 1 / eps))
        return (1 - eps ** 2) * G if tau < v / (G * eps ** 2) else 0.0
    mine = hytrack.run(controllers=["pd"], set={"t_end": 5}, feedforward=u_ff)["runs"]["pd"]
    assert mine["summary"]["status"] == "reached_end"
    # A callable has no breakpoints: CVODE steps across the jumps of (14) at its tolerance.
    assert np.allclose(mine["arc"]["r_q"][-1], built_in["r_q"][-1], atol=1e-4)
    assert np.allclose(mine["arc"]["r_v"][-1], built_in["r_v"][-1], atol=1e-4)
    with pytest.raises(ValueError, match=r"feedforward= \(a Python callable u_ff\(t\)\) raised TypeError"):
        hytrack.run(controllers=["pd"], set={"t_end": 1}, feedforward=lambda a, b: 0.0)
    late = hytrack.run(controllers=["pd"], set={"t_end": 3}, feedforward=lambda t: 0.0 if t < 1 else "x")
    assert "feedforward=" in late["runs"]["pd"]["summary"]["message"]


def test_the_python_sweep_returns_every_column_of_sweep_csv():
    out = hytrack.sweep(axes={"x1_0": (1.0, 2.0, 2)}, controllers=["dissipative"])
    header = ("q1_0,controller,status,converged,verdict,d_eps_initial,d_eps_final,d_eps_ultimate,"
              "time_to_converge,e_euclid_initial,e_euclid_final,reference_impact_count,plant_impact_count,"
              "missed_impacts,extra_impacts,max_impact_mismatch,last_impact_mismatch,contacts,sliding,end_time,"
              "theorem_two,u_requested_max,saturated_fraction,message")
    assert list(out) == header.split(",")
    for column in header.split(","):
        assert len(out[column]) == 2, column


def test_run_with_out_writes_what_compare_writes(tmp_path):
    import json
    law = {"mine": {"control": pd_with_params}}
    out = hytrack.run(controllers=["dissipative", "mine"], laws=law, set={"t_end": 6},
                      out=str(tmp_path / "run"), format=["csv", "mat"], plots=False)
    files = {p.name for p in (tmp_path / "run").iterdir()}
    for name in ["summary.json", "dissipative.csv", "dissipative.events.csv", "mine.csv",
                 "mine.events.csv", "fig2.gp", "fig3.gp", "impact_times.gp", "results.mat"]:
        assert name in files, name
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["controllers"][1]["d_eps_final"] == out["runs"]["mine"]["summary"]["d_eps_final"]
    rows = np.loadtxt(tmp_path / "run" / "mine.csv", delimiter=",", skiprows=1, usecols=(0, 5, 6))
    assert np.array_equal(rows[:, 0], out["runs"]["mine"]["arc"]["t"])
    assert np.array_equal(rows[:, 1], out["runs"]["mine"]["arc"]["q"][:, 0])
    assert np.array_equal(rows[:, 2], out["runs"]["mine"]["arc"]["v"][:, 0])
    import scipy.io
    mat = scipy.io.loadmat(tmp_path / "run" / "results.mat", squeeze_me=True, struct_as_record=False)
    assert np.array_equal(mat["mine"].q1, rows[:, 1])


def test_an_n_dof_scenario_runs_from_python_with_n_columns():
    import os
    src = os.environ.get("HYTRACK_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
    out = hytrack.run(file=os.path.join(src, "examples", "scenarios", "urdf-three-link.yaml"), set={"t_end": 2.2})
    run = out["runs"]["pd"]
    assert out["scenario"]["model"]["n"] == 3
    assert run["summary"]["status"] == "reached_end"
    for key in ["r_q", "r_v", "q", "v", "u"]:
        assert run["arc"][key].shape == (len(run["arc"]["t"]), 3), key
    assert len(run["summary"]["plant_impacts"]) == len(run["summary"]["reference_impacts"]) == 4
    with pytest.raises(ValueError, match=r"x0.q = \[0.1\]"):
        hytrack.run(text="model: {type: planar_arm}\nreference: {q_impact: [0.6, -1.2], v_pre: [-2, 0]}\nx0: {q: [0.1]}\n")


def test_an_n_dof_law_runs_sampled_and_saturated_from_python():
    import os
    src = os.environ.get("HYTRACK_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
    arm = os.path.join(src, "examples", "scenarios", "arm-floor.yaml")
    ideal = hytrack.run(file=arm)["runs"]["pd"]["summary"]
    held = hytrack.run(file=arm, set={"implementation.sample_period": 0.005, "implementation.u_max": 8})["runs"]["pd"]
    assert ideal["saturated_fraction"] == 0.0
    assert held["summary"]["saturated_fraction"] > 0.1
    assert held["summary"]["u_requested_max"] > 8.0
    assert np.abs(held["arc"]["u"]).max() <= 8.0 + 1e-12


def _two_mass_text(model_block):
    import os
    src = os.environ.get("HYTRACK_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
    lines = open(os.path.join(src, "examples", "scenarios", "two-mass.yaml")).read().splitlines()
    out, skipping = [], False
    for line in lines:
        if line.startswith("model:"):
            out.append(model_block)
            skipping = True
            continue
        if skipping and line.startswith("  "):
            continue
        skipping = False
        out.append(line)
    return "\n".join(out) + "\n"


def test_an_n_dof_model_from_python_callables_runs_as_the_built_in():
    M = np.diag([1.0, 0.5])
    C = np.diag([0.1, 0.05])
    K = np.array([[60.0, -20.0], [-20.0, 20.0]])
    f = np.array([-9.81, -4.905])
    model = {"n": 2, "M": lambda q: M, "h": lambda t, q, v: C @ v + K @ q - f,
             "g_N": lambda q: q[0], "W": lambda q: np.array([1.0, 0.0]), "restitution": 0.6}
    built_in = hytrack.run(text=_two_mass_text(
        "model: {type: linear, M: [[1.0, 0.0], [0.0, 0.5]], C: [[0.1, 0.0], [0.0, 0.05]], "
        "K: [[60.0, -20.0], [-20.0, 20.0]], force: [-9.81, -4.905], w: [1.0, 0.0], restitution: 0.6}"))["runs"]["pd"]
    python = hytrack.run(text=_two_mass_text("model: {type: python}"), model=model)["runs"]["pd"]
    assert python["summary"]["status"] == "reached_end"
    a, b = built_in["summary"]["plant_impacts"], python["summary"]["plant_impacts"]
    assert len(a) == len(b) == 7
    assert np.allclose(a, b, rtol=0, atol=1e-9)
    assert np.allclose(built_in["arc"]["q"], python["arc"]["q"], rtol=0, atol=1e-8)
    # Without W: central differences of g_N, about 1e-9 accurate.
    no_w = dict(model)
    del no_w["W"]
    c = hytrack.run(text=_two_mass_text("model: {type: python}"), model=no_w)["runs"]["pd"]["summary"]["plant_impacts"]
    assert np.allclose(a, c, rtol=0, atol=1e-7)


@pytest.mark.parametrize("change, says", [
    ({"W": lambda q: np.array([2.0, 0.0])}, r"the derivative of g_N with respect to q1"),
    ({"g_N": None}, r"model\['g_N'\] is not callable"),
    ({"typo": 1}, r"model\['typo'\]. Violated constraint: a known key"),
])
def test_a_python_model_is_checked_before_it_runs(change, says):
    model = {"n": 2, "M": lambda q: np.eye(2), "h": lambda t, q, v: np.zeros(2),
             "g_N": lambda q: q[0], "W": lambda q: np.array([1.0, 0.0])}
    model.update(change)
    with pytest.raises(ValueError, match=says):
        hytrack.run(text=_two_mass_text("model: {type: python}"), model=model)


def test_a_python_model_that_fails_mid_run_ends_it_with_model_failure():
    def h(t, q, v):
        if t > 1.0:
            raise RuntimeError("out of range")
        return np.array([9.81, 4.905])
    model = {"n": 2, "M": lambda q: np.eye(2), "h": h, "g_N": lambda q: q[0]}
    s = hytrack.run(text=_two_mass_text("model: {type: python}"), model=model)["runs"]["pd"]["summary"]
    assert s["status"] == "model_failure"
    assert "model['h'] raised" in s["message"] and "out of range" in s["message"]
    assert 0.99 < s["end_time"] <= 1.0  # the last accepted step before the failure is kept
    with pytest.raises(ValueError, match=r"model.type = 'python'. Violated constraint: a model given from Python"):
        hytrack.run(text=_two_mass_text("model: {type: python}"))


def test_an_n_dof_sweep_from_python_equals_the_command_line(tmp_path):
    import os, subprocess, csv
    src = os.environ.get("HYTRACK_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
    arm = os.path.join(src, "examples", "scenarios", "arm-floor.yaml")
    axes = {"x0.q.0": (0.5, 0.7, 3), "x0.q.1": (-1.3, -1.1, 3)}
    py = hytrack.sweep(file=arm, axes=axes, threads=2, out=str(tmp_path / "py"), plots=False)
    assert list(py)[:2] == ["q1_0", "q2_0"]
    assert len(py["status"]) == 27  # 9 points x the scenario's 3 laws
    assert list(py["controller"][:3]) == ["pd", "dissipative", "ideal"]
    cli = os.path.join(os.path.dirname(hytrack.__file__), "..", "apps", "hytrack")
    if not os.path.exists(cli):
        pytest.skip("the hytrack command line is not built next to the module")
    subprocess.run([cli, "sweep", "--scenario", arm, "--set", "x0.q.0=0.5:0.7:3", "--set", "x0.q.1=-1.3:-1.1:3",
                    "--no-plots", "--out", str(tmp_path / "s")], check=True, capture_output=True)
    # out= writes what the command line writes: sweep.csv and the heat maps' data and scripts.
    for name in ["sweep.csv", "roa_pd.dat", "roa_pd.gp", "roa_ideal.dat", "roa_dissipative.gp"]:
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "s" / name).read_bytes(), name
    rows = list(csv.DictReader(open(tmp_path / "s" / "sweep.csv")))
    assert [r["status"] for r in rows] == list(py["status"])
    assert np.array_equal([float(r["e_euclid_final"]) for r in rows], py["e_euclid_final"], equal_nan=True)
    assert np.array_equal([float(r["d_eps_final"]) for r in rows], py["d_eps_final"], equal_nan=True)
    assert [int(r["converged"]) for r in rows] == [int(c) for c in py["converged"]]


def test_reference_spreading_runs_from_python_with_a_detection_delay():
    # the spreading laws by name, their options through set=; with gains (4, 4) the
    # plant lands before the reference and, detected 10 ms later, switches back to the nominal
    # reference 10 ms after its own impact (a mode_switch event), not at the reference's.
    strong = {"gains.kp": 4, "gains.kd": 4, "gains.P": "synthesize",
              "controllers.hybrid-pd.detection_delay": 0.01}
    res = hytrack.run(file=os.path.join(EXAMPLES, "schools.yaml"), set=strong,
                      controllers=["hybrid-pd"], plots=False)
    events = res["runs"]["hybrid-pd"]["events"]
    plant = [e["t"] for e in events if e["kind"] == "impact" and e["copy"] == "plant"]
    switches = [e for e in events if e["kind"] == "mode_switch"]
    assert len(switches) >= 9
    for s in switches:
        assert s["mode_before"] == 1 and s["mode_after"] == 0  # ante -> nominal
        assert min(abs(s["t"] - 0.01 - t) for t in plant) < 1e-12


def test_controllers_take_a_laws_options_as_scenario_entries():
    # controllers= entries as a scenario file's: a dict with the law's options replaces the
    # scenario's list, for 1-DOF and n-DOF scenarios, in run() and sweep(); the same run as the
    # file with that list.
    entries = ["pd", {"name": "hybrid-pd", "detection_delay": 0.01, "interim": True}]
    given = hytrack.run(controllers=entries, set={"t_end": 6}, plots=False)["runs"]
    written = hytrack.run(text="t_end: 6\ncontrollers: [pd, {name: hybrid-pd, detection_delay: 0.01, interim: true}]\n",
                          plots=False)["runs"]
    assert list(given) == ["pd", "hybrid-pd"]
    for name in given:
        assert np.array_equal(given[name]["arc"]["q"], written[name]["arc"]["q"])
        assert np.array_equal(given[name]["arc"]["v"], written[name]["arc"]["v"])
        assert given[name]["events"] == written[name]["events"]
    switches = [e for e in given["hybrid-pd"]["events"] if e["kind"] == "mode_switch"]
    assert switches, "the hybrid PD switches its mode at a detection"
    # n DOF: the two-mass oscillator with the hybrid PD's options, and a sweep of it.
    text = _two_mass_text("model: {type: linear, M: [[1.0, 0.0], [0.0, 0.5]], C: [[0.1, 0.0], [0.0, 0.05]], "
                          "K: [[60.0, -20.0], [-20.0, 20.0]], force: [-9.81, -4.905], w: [1.0, 0.0], restitution: 0.6}")
    n_given = hytrack.run(text=text, controllers=[{"name": "hybrid-pd", "detection_delay": 0.002}])["runs"]
    n_written = hytrack.run(text=text.replace("controllers: [pd, dissipative, ideal]",
                                              "controllers: [{name: hybrid-pd, detection_delay: 0.002}]"))["runs"]
    assert list(n_given) == ["hybrid-pd"]
    assert np.array_equal(n_given["hybrid-pd"]["arc"]["q"], n_written["hybrid-pd"]["arc"]["q"])
    swept = hytrack.sweep(text=text, axes={"x0.q.0": (0.05, 0.1, 2)},
                          controllers=["pd", {"name": "hybrid-pd", "detection_delay": 0.002}])
    assert list(swept["controller"]) == ["pd", "hybrid-pd"] * 2
    swept_written = hytrack.sweep(text=text.replace("controllers: [pd, dissipative, ideal]",
                                                    "controllers: [pd, {name: hybrid-pd, detection_delay: 0.002}]"),
                                  axes={"x0.q.0": (0.05, 0.1, 2)})
    assert np.array_equal(swept["d_eps_final"], swept_written["d_eps_final"])
    assert np.array_equal(swept["plant_impact_count"], swept_written["plant_impact_count"])
    with pytest.raises(ValueError, match=r"controllers\[1\] = .*a dict with \"name\""):
        hytrack.run(controllers=["pd", {"detection_delay": 0.01}])
    with pytest.raises(ValueError, match=r"controllers\[1\]\.detection_delay = -1"):
        hytrack.run(controllers=["pd", {"name": "hybrid-pd", "detection_delay": -1}])


# One law interface for every model, and the plant without a reference.

def computed_torque_pd(kp, kd):
    """The computed-torque PD of the built-in "pd" law, u = M (r_a - kp (q - r_q) - kd (v - r_v)) + h,
    in the general form (NumPy arrays of n entries, M n x n)."""
    def control(t, r_q, r_v, r_a, q, v, M, h, mode):
        return M @ (r_a - kp * (q - r_q) - kd * (v - r_v)) + h
    return {"control": control}


def test_a_python_computed_torque_pd_is_the_built_in_pd_on_the_arm():
    out = hytrack.run(file=os.path.join(EXAMPLES, "arm-floor.yaml"), controllers=["pd", "mine"],
                      laws={"mine": computed_torque_pd(100.0, 20.0)})
    a, b = out["runs"]["pd"], out["runs"]["mine"]
    assert b["summary"]["status"] == "reached_end"
    assert np.array_equal(a["arc"]["t"], b["arc"]["t"])
    assert np.max(np.abs(a["arc"]["q"] - b["arc"]["q"])) < 1e-9
    assert np.max(np.abs(a["arc"]["u"] - b["arc"]["u"])) < 1e-7
    assert np.allclose(a["summary"]["plant_impacts"], b["summary"]["plant_impacts"], rtol=0, atol=1e-9)


def test_a_dropped_mass_alone_bounces_at_the_closed_form_times():
    # u = 0 on the paper's plant, x(0) = (5, 0), G = 10, e = 1/2: the first impact at 1 s with
    # v- = -10, then flights of 2 v+/G = 1, 1/2, 1/4, ... s: impacts at 2, 2.5, 2.75, ... and
    # accumulation at t_inf = 1 + 1/(1 - 1/2) = 3, after which it rests on the stop.
    text = ("plant: {force: {type: standard, constant: -10}, restitution: 0.5}\n"
            "reference: none\nx0: [5, 0]\nt_end: 4\n")
    out = hytrack.run(text=text)
    assert list(out["runs"]) == ["none"]
    run = out["runs"]["none"]
    s = run["summary"]
    assert s["status"] == "reached_end" and s["verdict"] == "no_reference"
    closed = [1.0 + sum(0.5 ** i for i in range(k)) for k in range(8)]
    assert np.allclose(s["plant_impacts"][:8], closed, rtol=0, atol=1e-9)
    zeno = [e for e in run["events"] if e["kind"] == "zeno"]
    assert len(zeno) == 1 and zeno[0]["value"] == pytest.approx(3.0, abs=1e-6)
    assert s["contact"]["at_end"] and s["contact"]["count"] == 1
    for key in ("r_q", "r_v", "j_r", "d_eps", "e_euclid", "V"):
        assert key not in run["arc"], key
    rest = run["arc"]["t"] > 3.01
    assert np.all(run["arc"]["contact"][rest] == 1) and np.all(np.abs(run["arc"]["q"][rest]) < 1e-9)
    # The contact force carries the weight: lambda = G on the unit mass.
    assert np.allclose(run["arc"]["lambda"][rest], 10.0, rtol=1e-9)


def test_a_push_lifts_the_resting_mass_off_at_its_breakpoint():
    # mass-push.yaml: at rest on the stop until the push u = 15 > G starts at t = 2; it leaves the
    # push at q = 0.4, v = 2 and lands at t = 2.4 + (2 + sqrt(12))/10.
    run = hytrack.run(file=os.path.join(EXAMPLES, "mass-push.yaml"))["runs"]["push"]
    lift = [e for e in run["events"] if e["kind"] == "lift_off"]
    assert len(lift) == 1 and lift[0]["t"] == pytest.approx(2.0, abs=1e-12)
    first = run["summary"]["plant_impacts"][0]
    assert first == pytest.approx(2.4 + (2.0 + np.sqrt(12.0)) / 10.0, abs=1e-9)


def hold_law(q_d, kp=100.0, kd=20.0):
    def control(t, r_q, r_v, r_a, q, v, M, h, mode):
        assert np.all(np.isnan(r_q)) and np.all(np.isnan(r_a))  # no reference
        return M @ (-kp * (q - q_d) - kd * v) + h
    return {"control": control}


def test_a_python_law_holds_the_arm_alone_with_the_closed_form_error():
    # u = M(-kp (q - q_d) - kd v) + h gives e'' + 20 e' + 100 e = 0 exactly: e(t) = e0 (1 + 10 t) e^(-10 t)
    # from rest; the expression law of arm-hold.yaml is the same law written as text.
    q_d = np.array([0.8, -1.0])
    out = hytrack.run(file=os.path.join(EXAMPLES, "arm-hold.yaml"), controllers=["hold", "mine"],
                      laws={"mine": hold_law(q_d)})
    e0 = np.array([0.6, -0.8]) - q_d
    for name in ("hold", "mine"):
        arc = out["runs"][name]["arc"]
        t = arc["t"][:, None]
        closed = q_d + e0 * (1.0 + 10.0 * t) * np.exp(-10.0 * t)
        assert np.max(np.abs(arc["q"] - closed)) < 1e-7, name
        assert out["runs"][name]["summary"]["plant_impact_count"] == 0
    assert np.max(np.abs(out["runs"]["hold"]["arc"]["q"] - out["runs"]["mine"]["arc"]["q"])) < 1e-9


def test_a_plant_alone_sweeps_from_python():
    text = ("plant: {force: {type: standard, constant: -10}, restitution: 0.5}\n"
            "reference: none\nx0: [5, 0]\nt_end: 2.5\n")
    out = hytrack.sweep(text=text, axes={"x1_0": (5.0, 20.0, 2)})
    assert list(out["q1_0"]) == [5.0, 20.0]
    assert list(out["verdict"]) == ["no_reference", "no_reference"]
    # Impacts before 2.5 s: 1, 2 (from 5 m); from 20 m the first at 2 s.
    assert list(out["plant_impact_count"]) == [2, 1]


def test_a_python_law_on_the_n_dof_arm_is_refused_in_the_paper_plants_names():
    with pytest.raises(ValueError, match=r"laws\['mine'\]\['control'\].*the general form"):
        hytrack.run(file=os.path.join(EXAMPLES, "arm-floor.yaml"), controllers=["mine"],
                    laws={"mine": {"control": pd_without_params}})


def test_a_python_law_that_needs_a_reference_says_so_without_one():
    with pytest.raises(ValueError, match=r"law 'mine': control\(\) returned nan .*no reference"):
        hytrack.run(file=os.path.join(EXAMPLES, "arm-drop.yaml"), controllers=["mine"],
                    laws={"mine": computed_torque_pd(100.0, 20.0)})


def _same(python, written, path="summary"):
    """Python's objects equal the JSON's: the same keys, lists for lists, NaN where null is NaN."""
    if isinstance(written, dict):
        assert isinstance(python, dict) and set(python) == set(written), path
        for key in written:
            _same(python[key], written[key], f"{path}.{key}")
    elif isinstance(written, list):
        assert isinstance(python, list) and len(python) == len(written), path
        for i, (a, b) in enumerate(zip(python, written)):
            _same(a, b, f"{path}[{i}]")
    elif isinstance(written, float) and np.isnan(written):
        assert np.isnan(python), path
    else:
        assert python == written and isinstance(python, bool) == isinstance(written, bool), path


@pytest.mark.parametrize("scenario", [None, "arm-floor.yaml", "arm-drop.yaml"])
def test_the_python_summary_is_the_summary_json_of_the_same_run(tmp_path, scenario):
    import json
    file = {} if scenario is None else {"file": os.path.join(EXAMPLES, scenario)}
    out = hytrack.run(out=str(tmp_path / "o"), plots=False, set={"t_end": 3}, **file)
    written = json.loads((tmp_path / "o" / "summary.json").read_text(), parse_constant=float)
    _same(out["scenario"], written["scenario"], "scenario")
    assert list(out["runs"]) == [c["name"] for c in written["controllers"]]
    for run, summary in zip(out["runs"].values(), written["controllers"]):
        _same(run["summary"], summary, summary["name"])


def test_set_takes_what_the_scenario_file_takes_and_its_errors_say_set():
    arm = os.path.join(EXAMPLES, "arm-floor.yaml")
    rows = hytrack.run(file=arm, set={"gains.kp": [[100, 0], [0, 80]], "gains.P": "synthesize", "t_end": 1})
    diagonal = hytrack.run(file=arm, set={"gains.kp": np.array([100.0, 80.0]), "gains.P": "synthesize", "t_end": 1})
    for law in rows["runs"]:
        assert np.array_equal(rows["runs"][law]["arc"]["q"], diagonal["runs"][law]["arc"]["q"]), law
    with pytest.raises(ValueError, match=r"model.restitution = 1.5. Violated constraint: 0 < restitution <= 1. \(set in set=\)"):
        hytrack.run(file=arm, set={"model.restitution": 1.5})
    with pytest.raises(ValueError, match=r"gains.kp = \[1, 2, 3\]. Violated constraint: .*for the model's n = 2"):
        hytrack.run(file=arm, set={"gains.kp": [1, 2, 3]})


def test_impact_configuration_lies_on_the_constraint_and_makes_a_reference():
    arm = os.path.join(EXAMPLES, "arm-floor.yaml")
    c = hytrack.impact_configuration([0.6, -1.0], file=arm)
    assert c["converged"] and abs(c["gap"]) <= 1e-12
    l1 = l2 = 0.5  # the tip's height l1 sin q1 + l2 sin(q1 + q2) is zero
    assert abs(l1 * np.sin(c["q"][0]) + l2 * np.sin(c["q"][0] + c["q"][1])) <= 1e-12
    out = hytrack.run(text="model: {type: planar_arm}\nreference: {q_impact: %s, v_pre: [-2, 0], period: 0.5}\n"
                      % list(c["q"]), set={"t_end": 1})
    assert out["runs"]["pd"]["summary"]["status"] == "reached_end"


def test_sweep_format_mat_holds_sweep_csv(tmp_path):
    import csv, subprocess
    import scipy.io
    cli = os.path.join(os.path.dirname(hytrack.__file__), "..", "apps", "hytrack")
    if not os.path.exists(cli):
        pytest.skip("the hytrack command line is not built next to the module")
    subprocess.run([cli, "sweep", "--x1", "1:3:3", "--set", "gains.kd=0.4:0.6:2", "--format", "mat", "--no-plots",
                    "--out", str(tmp_path / "s")], check=True, capture_output=True)
    rows = list(csv.DictReader(open(tmp_path / "s" / "sweep.csv")))
    mat = scipy.io.loadmat(tmp_path / "s" / "sweep.mat", squeeze_me=True, struct_as_record=False)["sweep"]
    assert list(mat._fieldnames) == [name.replace(".", "_") for name in rows[0]]
    for column in rows[0]:
        field = getattr(mat, column.replace(".", "_"))
        if column in ("controller", "status", "verdict", "theorem_two", "message"):
            # scipy reads an empty string of a cell array as an empty array
            text = ["" if isinstance(x, np.ndarray) and x.size == 0 else str(x) for x in field]
            assert text == [r[column] for r in rows], column
        else:
            assert np.array_equal(field, [float(r[column]) for r in rows], equal_nan=True), column


def test_a_ball_stack_bounces_as_one_body_and_a_level_rod_rests_on_both_ends():
    # Two balls (3 kg below, 1 kg above) on a floor, falling together at 2 m/s: g1 = q1, g2 = q2 - q1.
    out = hytrack.multi_contact_impact(np.diag([3.0, 1.0]), np.array([[1.0, 0.0], [-1.0, 1.0]]),
                                       np.zeros(2), np.array([-2.0, -2.0]), np.array([0.7, 0.7]))
    assert out["solved"] and out["involved"] == [0, 1]
    assert np.allclose(out["v_post"], [1.4, 1.4], atol=1e-13)
    assert np.allclose(out["impulse"], [13.6, 3.4], atol=1e-12)
    # A uniform rod (2 kg, 1.2 m) resting level on both ends carries half its weight on each.
    m, L = 2.0, 1.2
    W = np.array([[0.0, 1.0, -L / 2], [0.0, 1.0, L / 2]])
    f = hytrack.multi_contact_forces(np.diag([m, m, m * L * L / 12]), W, np.zeros(2), np.zeros(2), np.zeros(2),
                                     np.array([0.0, -m * 9.81, 0.0]), [0, 1])
    assert f["solved"] and f["lifting"] == []
    assert np.allclose(f["lambda"], [m * 9.81 / 2] * 2, atol=1e-12)
    with pytest.raises(ValueError, match=r"restitution\[1\] = 1.5"):
        hytrack.multi_contact_impact(np.eye(2), np.eye(2), np.zeros(2), -np.ones(2), np.array([0.5, 1.5]))
