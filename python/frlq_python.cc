// The frlq Python module (pybind11): numpy arrays in and out, results as Python objects.
//
//   import frlq
//   problem = frlq.load_problem("problems/two_mass_belt")
//   plant = problem.truth_model({"K_belt": 2e5})        # frlq.StateSpace, A/B/C/D numpy
//   s = frlq.solve_care(A, B, Q, R)                     # dict: X, K, poles, residual, estimates
//   e = frlq.evaluate_frlq(problem, frlq.FrlqWeights(alpha_s=0.02, beta_s=0.2, q=1000))
//   (the weights are required keywords: no problem-neutral default exists)
//
// Errors are Python exceptions carrying the C++ messages: bad input (a file, a key, a value)
// raises frlq.InputError (a ValueError), a broken call contract frlq.ContractError (a
// ValueError), a Riccati equation without a (computable) stabilizing solution frlq.RiccatiError
// (a RuntimeError, with .status), a failed FRLQ synthesis frlq.SynthesisError (RuntimeError).
// Results that the C++ side already serializes (design evaluations, tuning and identification
// outcomes) are converted through their JSON form, so the Python dicts have the same keys as the
// result files the CLI writes. No exception crosses into C++ callers: everything here is a leaf.
#include <pybind11/complex.h>
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "control/design_evaluation_json.h"
#include "control/design_evaluator.h"
#include "control/frequency_weight.h"
#include "control/frlq_synthesis.h"
#include "control/problem_settings.h"
#include "control/riccati.h"
#include "core/input_error.h"
#include "identify/identification_config.h"
#include "linear/frequency_response.h"
#include "linear/state_space.h"
#include "model/problem.h"
#include "tune/tuning_config.h"
#include "tune/tuning_run.h"

namespace py = pybind11;

namespace frlq {
namespace {

// Python exception types, created in the module init (static storage: pybind11's idiom).
PyObject* g_input_error = nullptr;
PyObject* g_riccati_error = nullptr;
PyObject* g_synthesis_error = nullptr;

// nlohmann::json -> Python object through the json module (exact for every JSON value; NaN
// written as null by the result writers stays None).
py::object ToPython(const nlohmann::json& value) {
  // Not a static py::object: it would be released after the interpreter is finalized.
  return py::module_::import("json").attr("loads")(value.dump());
}

[[noreturn]] void RaiseRiccati(RiccatiStatus status, const std::string& message) {
  if (status == RiccatiStatus::kInvalidInput) {  // bad data, not a property of the equation
    PyErr_SetString(g_input_error, message.c_str());
    throw py::error_already_set();
  }
  py::object error =
      py::reinterpret_borrow<py::object>(g_riccati_error)(std::string(ToString(status)) + ": " +
                                                          message);
  error.attr("status") = ToString(status);
  PyErr_SetObject(g_riccati_error, error.ptr());
  throw py::error_already_set();
}

RiccatiOptions MakeRiccatiOptions(const py::kwargs& kwargs) {
  RiccatiOptions o;
  for (const auto& [key_handle, value] : kwargs) {
    const std::string key = py::cast<std::string>(key_handle);
    if (key == "imaginary_axis_tolerance") {
      o.imaginary_axis_tolerance = py::cast<double>(value);
    } else if (key == "max_refinement_steps") {
      o.max_refinement_steps = py::cast<int>(value);
    } else if (key == "relative_residual_tolerance") {
      o.relative_residual_tolerance = py::cast<double>(value);
    } else if (key == "scale_hamiltonian") {
      o.scale_hamiltonian = py::cast<bool>(value);
    } else if (key == "max_subspace_condition") {
      o.max_subspace_condition = py::cast<double>(value);
    } else if (key == "detectability_tolerance") {
      o.detectability_tolerance = py::cast<double>(value);
    } else if (key == "pbh_tolerance") {
      o.pbh_tolerance = py::cast<double>(value);
    } else if (key == "max_forward_error_estimate") {
      o.max_forward_error_estimate = py::cast<double>(value);
    } else if (key == "allow_indefinite_q") {
      o.allow_indefinite_q = py::cast<bool>(value);
    } else if (key == "resolve_near_axis") {
      o.resolve_near_axis = py::cast<bool>(value);
    } else {
      throw InputError("", "RiccatiOptions." + key, "", "a RiccatiOptions field "
                       "(imaginary_axis_tolerance, max_refinement_steps, "
                       "relative_residual_tolerance, scale_hamiltonian, max_subspace_condition, "
                       "detectability_tolerance, pbh_tolerance, max_forward_error_estimate, "
                       "allow_indefinite_q, resolve_near_axis)");
    }
  }
  std::string error;
  if (!o.IsValid(&error)) throw InputError("", "", "", error);
  return o;
}

py::dict SolutionDict(const RiccatiSolution& s) {
  py::dict d;
  d["X"] = s.X;
  d["K"] = s.K;
  d["closed_loop_poles"] = s.closed_loop_poles;
  d["residual_norm"] = s.residual_norm;
  d["relative_residual"] = s.relative_residual;
  d["refinement_steps"] = s.refinement_steps;
  d["condition_estimate"] = s.condition_estimate;
  d["forward_error_estimate"] = s.forward_error_estimate;
  d["gain_error_estimate"] = s.gain_error_estimate;
  d["gain_error_norm_estimate"] = s.gain_error_norm_estimate;
  d["inverse_separation"] = s.inverse_separation;
  d["method"] = s.method;
  return d;
}

template <typename Solver>
py::dict SolveRiccati(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                      const Eigen::MatrixXd& R, const std::optional<Eigen::MatrixXd>& N,
                      const py::kwargs& kwargs) {
  Solver solver(MakeRiccatiOptions(kwargs));
  solver.compute(A, B, Q, R, N ? *N : Eigen::MatrixXd());
  if (solver.info() != RiccatiStatus::kSuccess) RaiseRiccati(solver.info(), solver.message());
  return SolutionDict(solver.solution());
}

FrlqWeights MakeWeights(double alpha_s, double beta_s, double r, double q,
                        double integral_weight) {
  FrlqWeights w = MakeFirstOrderWeights(alpha_s, beta_s, r, q);
  w.output.integral_weight = integral_weight;
  std::string error;
  if (!w.IsValid(&error)) throw InputError("", "", "", error);
  return w;
}

// The truth model of a problem at the nominal parameters with `values` replaced.
StateSpace TruthAt(const Problem& problem, const std::map<std::string, double>& values) {
  MechanicalNetwork truth = problem.truth;
  for (const auto& [name, value] : values) truth.SetNominalParameter(name, value);
  return truth.AssembleStateSpace();
}

const StateSpace& DesignModelOf(const Problem& problem, const std::optional<std::string>& name) {
  const std::string key = name ? *name : problem.default_design_model;
  const auto it = problem.design_models.find(key);
  if (it == problem.design_models.end()) {
    std::string known;
    for (const auto& [model_name, model] : problem.design_models) {
      known += (known.empty() ? "" : ", ") + model_name;
    }
    throw InputError(problem.directory + "/design_model.yaml", "design model", key,
                     "one of: " + known);
  }
  return it->second;
}

py::dict SynthesisDict(const FrlqSynthesis& s) {
  py::dict d;
  d["K"] = s.K;
  d["Kx"] = Eigen::RowVectorXd(s.Kx);
  d["Kz"] = Eigen::RowVectorXd(s.Kz);
  d["Ki"] = Eigen::RowVectorXd(s.Ki);
  d["closed_loop_poles"] = s.closed_loop_poles;
  d["controller"] = s.controller;
  d["riccati"] = SolutionDict(s.riccati);
  d["report"] = s.FullReport();
  return d;
}

py::dict EvaluationDict(const DesignEvaluation& e) {
  py::dict d = ToPython(ToJson(e)).cast<py::dict>();
  d["status"] = ToString(e.status);
  d["message"] = e.message;
  d["K"] = Eigen::RowVectorXd(e.K);
  d["time_s"] = Eigen::VectorXd(e.time_s);
  d["position_m"] = Eigen::VectorXd(e.position_m);
  d["command"] = Eigen::VectorXd(e.command);
  d["closed_loop_poles"] = Eigen::VectorXcd(e.closed_loop_poles);
  return d;
}

}  // namespace
}  // namespace frlq

PYBIND11_MODULE(frlq, m) {
  using namespace frlq;
  m.doc() = "frlq: identification, FRLQ/LQ controller synthesis, tuning and evaluation";

  // Exception types live as long as the process (deliberately leaked: a static object's
  // destructor would run after the interpreter is finalized).
  static PyObject* input_error =
      (new py::exception<InputError>(m, "InputError", PyExc_ValueError))->ptr();
  g_input_error = input_error;
  static PyObject* contract_error =
      (new py::exception<ContractError>(m, "ContractError", PyExc_ValueError))->ptr();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(input_error, e.what());
    } catch (const ContractError& e) {
      PyErr_SetString(contract_error, e.what());
    }
  });
  g_riccati_error =
      (new py::exception<std::runtime_error>(m, "RiccatiError", PyExc_RuntimeError))->ptr();
  g_synthesis_error =
      (new py::exception<std::runtime_error>(m, "SynthesisError", PyExc_RuntimeError))->ptr();

  // ---- StateSpace ----
  py::class_<StateSpace>(m, "StateSpace",
                         "x' = Ax + Bu, y = Cx + Du (x[k+1] = ... when sample_time_s > 0)")
      .def(py::init([](const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                       const Eigen::MatrixXd& C, const std::optional<Eigen::MatrixXd>& D,
                       double sample_time_s) {
             StateSpace s;
             s.A = A;
             s.B = B;
             s.C = C;
             s.D = D ? *D : Eigen::MatrixXd::Zero(C.rows(), B.cols());
             s.sample_time_s = sample_time_s;
             std::string error;
             if (!s.IsValid(&error)) throw InputError("", "StateSpace", "", error);
             return s;
           }),
           py::arg("A"), py::arg("B"), py::arg("C"), py::arg("D") = py::none(),
           py::arg("sample_time_s") = 0.0)
      .def_readonly("A", &StateSpace::A)
      .def_readonly("B", &StateSpace::B)
      .def_readonly("C", &StateSpace::C)
      .def_readonly("D", &StateSpace::D)
      .def_readonly("sample_time_s", &StateSpace::sample_time_s)
      .def_readonly("state_names", &StateSpace::state_names)
      .def_readonly("input_names", &StateSpace::input_names)
      .def_readonly("output_names", &StateSpace::output_names)
      .def("poles", [](const StateSpace& s) { return Poles(s); })
      .def(
          "output_index",
          [](const StateSpace& s, const std::string& name) {
            try {
              return s.OutputIndex(name);
            } catch (const std::out_of_range& e) {
              throw InputError("", "output", name, e.what());
            }
          },
          py::arg("name"))
      .def(
          "frequency_response",
          [](const StateSpace& s, const Eigen::VectorXd& omega_rad_s, Eigen::Index output,
             Eigen::Index input) {
            if (output < 0 || output >= s.num_outputs() || input < 0 ||
                input >= s.num_inputs()) {
              throw InputError("", "output/input", std::to_string(output) + "/" +
                                                       std::to_string(input),
                               "indices below " + std::to_string(s.num_outputs()) + "/" +
                                   std::to_string(s.num_inputs()));
            }
            return FrequencyResponse(s, omega_rad_s, output, input);
          },
          py::arg("omega_rad_s"), py::arg("output") = 0, py::arg("input") = 0,
          "Complex response G(j omega) (continuous) or G(exp(j omega T)) (discrete) of one "
          "channel at the frequencies omega_rad_s (rad/s).")
      .def("__repr__", [](const StateSpace& s) {
        std::ostringstream out;
        out << "<frlq.StateSpace " << s.num_states() << " states, " << s.num_inputs()
            << " inputs, " << s.num_outputs() << " outputs"
            << (s.is_discrete() ? ", T = " + std::to_string(s.sample_time_s) + " s" : "") << ">";
        return out.str();
      });

  // ---- Problems and models ----
  py::class_<Problem>(m, "Problem", "A problem folder: truth model, design models, spec")
      .def_readonly("directory", &Problem::directory)
      .def_readonly("default_design_model", &Problem::default_design_model)
      .def_property_readonly("parameter_names",
                             [](const Problem& p) { return p.truth.parameter_names(); })
      .def_property_readonly("nominal_parameters",
                             [](const Problem& p) {
                               std::map<std::string, double> out;
                               const Eigen::VectorXd v = p.truth.nominal_parameters();
                               const auto& names = p.truth.parameter_names();
                               for (size_t i = 0; i < names.size(); ++i) out[names[i]] = v(i);
                               return out;
                             })
      .def_property_readonly("design_model_names",
                             [](const Problem& p) {
                               std::vector<std::string> names;
                               for (const auto& [name, model] : p.design_models) {
                                 names.push_back(name);
                               }
                               return names;
                             })
      .def(
          "truth_model",
          [](const Problem& p, const std::map<std::string, double>& parameters) {
            return TruthAt(p, parameters);
          },
          py::arg("parameters") = std::map<std::string, double>{},
          "State space of the truth model at the nominal parameters with `parameters` "
          "(name -> value, SI units) replaced. InputError for an unknown name or a value that "
          "is not physical.")
      .def(
          "design_model",
          [](const Problem& p, const std::optional<std::string>& name) {
            return DesignModelOf(p, name);
          },
          py::arg("name") = py::none(), "A design model (the default one when name is None).")
      .def("__repr__", [](const Problem& p) {
        return "<frlq.Problem " + p.directory + ": " + std::to_string(p.truth.num_states()) +
               "-state truth, " + std::to_string(p.design_models.size()) + " design models>";
      });
  m.def(
      "load_problem",
      [](const std::string& directory, const std::string& parameters_file) {
        return LoadProblem(directory, parameters_file);
      },
      py::arg("directory"), py::arg("parameters_file") = "",
      "Loads problems/<name> (model.yaml, design_model.yaml, spec.yaml), optionally with a "
      "parameter-override YAML file (e.g. an identification's calibrated_parameters.yaml).");

  // ---- Riccati ----
  m.def("solve_care", &SolveRiccati<ContinuousRiccatiSolver>, py::arg("A"), py::arg("B"),
        py::arg("Q"), py::arg("R"), py::arg("N") = py::none(),
        "Stabilizing solution of A'X + XA - (XB + N)R^-1(B'X + N') + Q = 0 and K = "
        "R^-1(B'X + N'). Keyword arguments set RiccatiOptions fields. Returns a dict (X, K, "
        "closed_loop_poles, residuals, condition and error estimates, method); raises "
        "frlq.RiccatiError (with .status) when there is no stabilizing solution or it cannot "
        "be computed to the required accuracy.");
  m.def("solve_dare", &SolveRiccati<DiscreteRiccatiSolver>, py::arg("A"), py::arg("B"),
        py::arg("Q"), py::arg("R"), py::arg("N") = py::none(),
        "Stabilizing solution of X = A'XA - (A'XB + N)(R + B'XB)^-1(B'XA + N') + Q, K = "
        "(R + B'XB)^-1(B'XA + N'); as solve_care otherwise.");

  // ---- FRLQ synthesis and evaluation ----
  py::class_<FrlqWeights>(m, "FrlqWeights",
                          "W(s) = r (beta s + 1)/(alpha s + 1) on u, q on y^2, optional "
                          "integral weight (Lee & Rutherford 1999)")
      .def(py::init([](double alpha_s, double beta_s, double q, double r, double integral_weight) {
             return MakeWeights(alpha_s, beta_s, r, q, integral_weight);
           }),
           py::kw_only(), py::arg("alpha_s"), py::arg("beta_s"), py::arg("q"), py::arg("r") = 1.0,
           py::arg("integral_weight") = 0.0,
           "alpha_s, beta_s (s) and q are required keywords: they are the problem's design "
           "choice (the shipped IIBM values are alpha_s=0.02, beta_s=0.2, q=1000 in "
           "problems/iibm_axis1/); r defaults to 1 and integral_weight to 0 (no integral action).")
      .def_property_readonly("r", [](const FrlqWeights& w) { return w.input.r; })
      .def_property_readonly("q", [](const FrlqWeights& w) { return w.output.q; })
      .def_property_readonly("integral_weight",
                             [](const FrlqWeights& w) { return w.output.integral_weight; });
  m.def(
      "synthesize_frlq",
      [](const StateSpace& design_model, const FrlqWeights& weights) {
        const FrlqSynthesis s = SynthesizeFrlq(design_model, weights);
        if (!s.ok()) {
          PyErr_SetString(g_synthesis_error,
                          (std::string(ToString(s.status)) + ": " + s.message).c_str());
          throw py::error_already_set();
        }
        return SynthesisDict(s);
      },
      py::arg("design_model"), py::arg("weights"),
      "FRLQ gains and tracking controller for a continuous SISO design model. Returns a dict "
      "(K, Kx, Kz, Ki, closed_loop_poles, controller (StateSpace), riccati, report); raises "
      "frlq.SynthesisError with the reason.");
  m.def(
      "evaluate_frlq",
      [](const Problem& problem, const FrlqWeights& weights,
         const std::map<std::string, double>& parameters,
         const std::optional<std::string>& design_model, std::optional<double> servo_rate_hz,
         double horizon_s) {
        EvaluationOptions options = WithProblemSettings(EvaluationOptions{}, problem.spec);
        options.record_time_series = true;
        options.record_poles = true;
        options.horizon_s = horizon_s;
        if (servo_rate_hz) options.servo_rate_hz = *servo_rate_hz;
        std::string error;
        if (!options.IsValid(&error)) throw InputError("", "evaluation options", "", error);
        const DesignEvaluator evaluator(TruthAt(problem, parameters),
                                        DesignModelOf(problem, design_model), problem.spec,
                                        options);
        return EvaluationDict(evaluator.Evaluate(weights));
      },
      py::arg("problem"), py::arg("weights"),
      py::arg("parameters") = std::map<std::string, double>{},
      py::arg("design_model") = py::none(), py::arg("servo_rate_hz") = py::none(),
      py::arg("horizon_s") = 1.5,
      "Synthesizes the design on the design model and evaluates it on the truth model at "
      "`parameters` with the problem's spec, signals and disturbance tests (sampled-data "
      "controller at the servo rate). Returns the evaluation as in the CLI's result files plus "
      "status, time_s, position_m, command (numpy) and closed_loop_poles. A design that fails "
      "or misses the spec is a status, not an exception.");

  // ---- Runs from config files ----
  m.def(
      "run_tuning",
      [](const std::string& config_path, std::optional<long long> verify) {
        TuningConfig config = LoadTuningConfig(config_path);
        if (verify) EnableVerification(config, *verify);  // as `frlq tune --verify N`
        TuningOutcome outcome;
        {
          py::gil_scoped_release release;
          outcome = RunTuning(config);
        }
        py::dict d = ToPython(outcome.ToJson(config)).cast<py::dict>();
        d["status"] = ToString(outcome.status);
        d["message"] = outcome.message;
        d["design_values"] = outcome.design_values;
        return d;
      },
      py::arg("config_path"), py::arg("verify") = py::none(),
      "Runs `frlq tune CONFIG` without writing its output folder; returns result.json's content "
      "(without provenance) as a dict plus status, message and design_values. verify=N: the "
      "global verification with N samples, as `frlq tune --verify N` (result['verification']; "
      "N outside 1..100000 raises InputError).");
  m.def(
      "run_identification",
      [](const std::string& config_path) {
        const IdentificationConfig config = LoadIdentificationConfig(config_path);
        IdentificationOutcome outcome;
        {
          py::gil_scoped_release release;
          outcome = RunIdentification(config, "python: frlq.run_identification('" +
                                                  config_path + "')");
        }
        py::dict d;
        d["result_directory"] = outcome.result_directory;
        d["summary"] = outcome.summary_text;
        d["calibrated"] = outcome.calibrated;
        d["warnings"] = outcome.warnings;
        std::ifstream fit(outcome.result_directory + "/fit.json");
        d["fit"] = fit.good() ? ToPython(nlohmann::json::parse(fit)) : py::none();
        return d;
      },
      py::arg("config_path"),
      "Runs `frlq identify CONFIG` (writes its output_directory as the CLI does); returns "
      "result_directory, summary, calibrated (name, value) pairs, warnings and fit.json as a "
      "dict.");
}
