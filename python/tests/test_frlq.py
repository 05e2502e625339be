"""Tests of the frlq Python module (python/frlq_python.cc), run by CTest `python_module`.

Oracles: closed forms (scalar and double-integrator CARE, scalar DARE), scipy 1.10 as an
independent reference on 20 seeded random problems per equation, the 60-digit mpmath references
of tests/data/riccati (provenance in its README), and properties (residuals, stable loops,
frequency response against C (jwI - A)^-1 B computed with numpy). Errors: the C++ messages
arrive as Python exceptions of the documented types.
"""
import json
import math
import os

import numpy as np
import pytest

import frlq

SOURCE = os.environ.get("FRLQ_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
PROBLEM = os.path.join(SOURCE, "problems", "two_mass_belt")

# Closed forms are computed to a few ulps by the solver (condition <= 1e2 here).
ANALYTIC_TOL = 1e-12
# scipy and frlq are both backward stable; with cond(X) < 1e4 (checked) they agree to 1e-9.
SCIPY_TOL = 1e-9
# The gain accuracy against the extended-precision references.
GAIN_TOL = 1e-8


def rel(a, b):
    return np.linalg.norm(a - b) / max(np.linalg.norm(b), 1e-300)


# ------------------------------------------------------------------ Riccati


def test_care_double_integrator_closed_form():
    A = np.array([[0.0, 1.0], [0.0, 0.0]])
    B = np.array([[0.0], [1.0]])
    for q in (1e-4, 1.0, 1e3):
        for r in (0.01, 1.0, 50.0):
            s = frlq.solve_care(A, B, np.diag([q, 0.0]), np.array([[r]]))
            k1 = math.sqrt(q / r)
            expected = np.array([[k1, math.sqrt(2 * k1)]])
            assert rel(s["K"], expected) <= ANALYTIC_TOL
            assert s["X"].shape == (2, 2) and np.allclose(s["X"], s["X"].T, rtol=0, atol=0)
            assert np.all(s["closed_loop_poles"].real < 0)
            assert s["relative_residual"] <= 1e-10
            assert s["method"] in ("schur", "schur-unbalanced", "newton-restart")
            # The two gain error estimates bracket the actual error (riccati.h).
            assert 0 <= s["gain_error_estimate"] <= s["gain_error_norm_estimate"]
            assert rel(s["K"], expected) <= 20 * s["gain_error_norm_estimate"] + 1e-15


def test_dare_scalar_closed_form():
    b, q, r = 0.7, 2.0, 0.3
    for a in (0.5, 1.0, 2.0, -3.0):
        p = b * b / r
        lin = 1 - a * a - p * q
        x = (-lin + math.sqrt(lin * lin + 4 * p * q)) / (2 * p)
        s = frlq.solve_dare(np.array([[a]]), np.array([[b]]), np.array([[q]]), np.array([[r]]))
        assert abs(s["X"][0, 0] - x) <= ANALYTIC_TOL * x
        assert abs(s["K"][0, 0] - a * b * x / (r + b * b * x)) <= ANALYTIC_TOL * max(1, abs(a))


def random_problem(rng, n, m, discrete):
    A = rng.standard_normal((n, n)) / math.sqrt(n) * (1.2 if discrete else 1.0)
    B = rng.standard_normal((n, m))
    C = rng.standard_normal((n, n))
    F = rng.standard_normal((m, m))
    R = F @ F.T + np.eye(m)
    N = 0.2 * rng.standard_normal((n, m))
    Q = C.T @ C / n + 0.1 * np.eye(n) + N @ np.linalg.solve(R, N.T)
    return A, B, 0.5 * (Q + Q.T), R, N


@pytest.mark.parametrize("discrete", [False, True])
def test_riccati_matches_scipy_on_random_problems(discrete):
    import scipy.linalg

    rng = np.random.default_rng(20261217)
    compared = 0
    for draw in range(20):
        n, m = 1 + draw % 8, 1 + draw % 3
        A, B, Q, R, N = random_problem(rng, n, m, discrete)
        if discrete:
            X_ref = scipy.linalg.solve_discrete_are(A, B, Q, R, s=N)
            s = frlq.solve_dare(A, B, Q, R, N)
        else:
            X_ref = scipy.linalg.solve_continuous_are(A, B, Q, R, s=N)
            s = frlq.solve_care(A, B, Q, R, N)
        assert s["relative_residual"] <= 1e-10
        if np.linalg.cond(X_ref) < 1e4:
            assert rel(s["X"], X_ref) <= SCIPY_TOL, draw
            compared += 1
        poles = s["closed_loop_poles"]
        assert (np.abs(poles).max() < 1) if discrete else (poles.real.max() < 0)
    assert compared >= 15  # the comparison is not vacuous


@pytest.mark.parametrize("file,discrete", [("chains_mp.json", False), ("darex_mp.json", True)])
def test_riccati_against_extended_precision_references(file, discrete):
    with open(os.path.join(SOURCE, "tests", "data", "riccati", file)) as f:
        cases = json.load(f)["cases"]
    solved = 0
    for c in cases[:8]:
        A, B, Q, R, N = (np.array(c[k], dtype=float) for k in ("A", "B", "Q", "R", "N"))
        try:
            s = (frlq.solve_dare if discrete else frlq.solve_care)(A, B, Q, R, N)
        except frlq.RiccatiError as error:  # explicit refusal: allowed, must carry a status
            assert error.status in ("ill-conditioned (numerical failure)", "not converged")
            continue
        K_ref = np.array(c["K"])
        error = rel(s["K"], K_ref) if np.linalg.norm(K_ref) > 0 else np.linalg.norm(s["K"])
        assert error <= GAIN_TOL, c["name"]
        solved += 1
    assert solved >= 6


def test_riccati_refusals_are_exceptions_with_the_cause():
    A = np.diag([1.0, 2.0])
    B = np.array([[1.0], [0.0]])
    with pytest.raises(frlq.RiccatiError, match="not stabilizable") as info:
        frlq.solve_care(A, B, np.eye(2), np.eye(1))
    assert info.value.status == "no stabilizing solution"
    assert isinstance(info.value, RuntimeError)
    with pytest.raises(frlq.InputError, match="B is 3x1"):
        frlq.solve_care(-np.eye(2), np.ones((3, 1)), np.eye(2), np.eye(1))
    with pytest.raises(frlq.InputError, match="R is not positive definite"):
        frlq.solve_dare(-np.eye(1), np.eye(1), np.eye(1), -np.eye(1))
    with pytest.raises(ValueError, match="imaginary_axis_tolerance"):
        frlq.solve_care(-np.eye(1), np.eye(1), np.eye(1), np.eye(1), imaginary_axis_tolerance=0.0)
    # CAREX 2.8 at eps = 1e-6 (eigenvalues 5e-13 from the axis): solved by default, refused as
    # a numerical failure on request.
    e = 1e-6
    A = np.array([[-e, 1, 0, 0], [-1, -e, 0, 0], [0, 0, e, 1], [0, 0, -1, e]])
    K_ref = np.array([[0.9999990000015, 0.9999989999995, 1.0000010000015, 1.0000009999995]])
    s = frlq.solve_care(A, np.ones((4, 1)), np.ones((4, 4)), np.eye(1))
    assert rel(s["K"], K_ref) <= GAIN_TOL and s["method"].endswith("near-axis")
    with pytest.raises(frlq.RiccatiError, match="imaginary axis") as info:
        frlq.solve_care(A, np.ones((4, 1)), np.ones((4, 4)), np.eye(1), resolve_near_axis=False)
    assert info.value.status == "ill-conditioned (numerical failure)"
    with pytest.raises(frlq.InputError, match="RiccatiOptions.no_such_option"):
        frlq.solve_care(-np.eye(1), np.eye(1), np.eye(1), np.eye(1), no_such_option=1)


# ------------------------------------------------------------------ models


def test_load_problem_and_models():
    problem = frlq.load_problem(PROBLEM)
    assert problem.default_design_model in problem.design_model_names
    nominal = problem.nominal_parameters
    assert set(nominal) == set(problem.parameter_names)
    plant = problem.truth_model()
    assert plant.A.shape[0] == plant.B.shape[0] == plant.C.shape[1]
    assert len(plant.output_names) == plant.C.shape[0]
    design = problem.design_model()
    assert design.B.shape[1] == 1


def test_frequency_response_matches_numpy():
    problem = frlq.load_problem(PROBLEM)
    plant = problem.truth_model()
    omega = np.logspace(0, 4, 25)
    for output in range(plant.C.shape[0]):
        g = plant.frequency_response(omega, output, 0)
        n = plant.A.shape[0]
        for w, value in zip(omega, g):
            expected = (plant.C[output] @ np.linalg.solve(1j * w * np.eye(n) - plant.A,
                                                          plant.B[:, 0]) + plant.D[output, 0])
            assert abs(value - expected) <= 1e-9 * max(abs(expected), 1e-300)


def test_parameters_change_the_model_and_bad_values_raise():
    problem = frlq.load_problem(PROBLEM)
    name = problem.parameter_names[0]
    value = problem.nominal_parameters[name]
    base = problem.truth_model().A
    changed = problem.truth_model({name: 2.0 * value}).A
    assert not np.array_equal(base, changed)
    with pytest.raises(frlq.InputError, match="no_such_parameter"):
        problem.truth_model({"no_such_parameter": 1.0})
    with pytest.raises(frlq.InputError, match="design model"):
        problem.design_model("no_such_model")
    with pytest.raises(frlq.InputError) as info:
        frlq.load_problem(os.path.join(SOURCE, "problems", "does_not_exist"))
    assert "does_not_exist" in str(info.value)


def test_state_space_constructor():
    s = frlq.StateSpace(np.array([[-1.0]]), np.array([[1.0]]), np.array([[2.0]]))
    assert s.D.shape == (1, 1) and s.D[0, 0] == 0.0
    assert abs(s.frequency_response(np.array([0.0]))[0] - 2.0) < 1e-15
    with pytest.raises(frlq.InputError, match="B"):
        frlq.StateSpace(np.eye(2), np.ones((3, 1)), np.ones((1, 2)))


# ------------------------------------------------------------------ FRLQ


def test_synthesis_gain_solves_the_riccati_equation():
    design = frlq.load_problem(PROBLEM).design_model()
    for alpha, beta in ((0.02, 0.2), (0.01, 0.05), (0.005, 0.5)):
        s = frlq.synthesize_frlq(design, frlq.FrlqWeights(alpha_s=alpha, beta_s=beta, q=1e3))
        assert np.all(s["closed_loop_poles"].real < 0)
        assert s["riccati"]["relative_residual"] <= 1e-10
        assert rel(s["K"], s["riccati"]["K"]) <= 1e-15
        assert isinstance(s["controller"], frlq.StateSpace)
        assert s["controller"].B.shape[1] == 3  # [reference, position, velocity]
    with pytest.raises(ValueError):
        frlq.FrlqWeights(alpha_s=-1.0, beta_s=0.2, q=1000.0)
    # No problem-neutral default exists for the weights: they are required keywords.
    with pytest.raises(TypeError):
        frlq.FrlqWeights()


def test_evaluation_returns_metrics_and_time_series():
    problem = frlq.load_problem(PROBLEM)
    weights = frlq.FrlqWeights(alpha_s=0.02, beta_s=0.2, q=1000.0)  # the paper's Table 2 design
    e = frlq.evaluate_frlq(problem, weights, horizon_s=1.0, servo_rate_hz=1000.0)
    assert e["status"] in ("spec_met", "spec_not_met")
    assert e["time_s"].shape == e["position_m"].shape == e["command"].shape
    assert e["time_s"].size == 1001
    assert abs(e["time_s"][-1] - 1.0) < 1e-12
    assert abs(e["step"]["final_value_m"] - e["position_m"][-1]) <= 1e-12 * max(
        1.0, abs(e["position_m"][-1]))
    assert e["step"]["horizon_s"] == 1.0
    assert e["spec_met"] == (e["status"] == "spec_met")


def test_runs_from_config_raise_input_errors_naming_the_file():
    for run in (frlq.run_tuning, frlq.run_identification):
        with pytest.raises(frlq.InputError, match="no_such_config.yaml"):
            run("/nonexistent/no_such_config.yaml")


# ------------------------------------------------------------------ runs from configs


def test_run_identification_from_a_config(tmp_path):
    config = tmp_path / "identify.yaml"
    config.write_text(f"""
output_directory: {tmp_path / 'identify_out'}
problem: {PROBLEM}
measured_output: motor_position_m
data:
  file: {os.path.join(PROBLEM, 'data', 'sweep_0p5_300hz.csv')}
free_parameters:
  K_u: {{lower: 0.1, upper: 10.0, scale: log}}
  EA: {{lower: 5.0e3, upper: 5.0e5, scale: log}}
fit:
  residual: log_magnitude_phase
  loss: none
  starts: 1
  seed: 1
""")
    out = frlq.run_identification(str(config))
    assert out["result_directory"] == str(tmp_path / "identify_out")
    assert os.path.exists(os.path.join(out["result_directory"], "fit.json"))
    assert isinstance(out["fit"], dict) and out["fit"]  # fit.json as a dict
    names = [name for name, _ in out["calibrated"]]
    assert "K_u" in names and "EA" in names
    assert all(value > 0 for _, value in out["calibrated"])


def test_run_tuning_from_a_config(tmp_path):
    config = tmp_path / "tune.yaml"
    config.write_text(f"""
output_directory: {tmp_path / 'tune_out'}
problem: {PROBLEM}
design_model: rigid
design:
  controller: pd
  variables:
    kp_per_m: {{initial: 20.0, lower: 1.0, upper: 2000.0, scale: log}}
    kd_per_m_s: {{initial: 2.0, lower: 0.01, upper: 100.0, scale: log}}
evaluation:
  horizon_s: 1.0
  servo_rate_hz: 1000
objective: feedback_disturbance
# The metric constraints, not the default sampled ones: with them this PD finds feasible points
# within the 40 evaluations, so the run stops on its budget, the case tested here.
formulation: metrics
optimizer:
  backend: nlopt
  seed: 1
  num_starts: 1
  max_evaluations: 40
  nlopt:
    global_algorithm: ISRES
    local_algorithm: COBYLA
    global_max_evaluations: 20
    local_max_evaluations: 20
""")
    out = frlq.run_tuning(str(config))
    assert out["status"]  # a status string, whatever the verdict of so small a budget
    assert set(out["design_values"]) == {"kp_per_m", "kd_per_m_s"}
    assert 1.0 <= out["design_values"]["kp_per_m"] <= 2000.0
    assert not os.path.exists(tmp_path / "tune_out")  # run_tuning writes nothing
    # A budget stop is reported as such, not as convergence.
    assert out["optimizer"]["evaluations"] == 40
    assert out["optimizer"]["termination"] == "MAX_EVALUATIONS"
    assert out["verification"] is None  # off unless asked for
    # verify=N as `frlq tune --verify N`: the global verification, judged and seeded.
    verified = frlq.run_tuning(str(config), verify=16)
    v = verified["verification"]
    assert v["samples"] == 16 and v["seed"] == 1 and v["dimension"] == 2
    assert v["verdict"] in ("optimizer_best", "sample_better", "no_feasible_point")
    assert v["constraint_tolerance"] == 1e-6
    assert v["landscape"]["variables"] == ["kp_per_m", "kd_per_m_s"]
    with pytest.raises(frlq.InputError, match="--verify"):
        frlq.run_tuning(str(config), verify=0)
